# SPDX-License-Identifier: BSD-3-Clause
"""What a render keeps of its example, per texture (issues #13 and #26), at the defaults and at
`--structure 0`, beside histogram-preserving tiling and blending (Heitz and Neyret 2018, the peer
users pick instead): one JSON line per texture, then a Markdown table.

  /usr/bin/python3 tools/measure_fidelity.py LRPNOISE OUT_DIR [--texstats PATH] [--sheets] IMAGE...
  e.g. tools/measure_fidelity.py build/cli/lrpnoise /tmp/m --sheets data/*.png data/textures/*.png

Per texture, renders of 4 times the example's side (at most 1024 px) at seed 1:
  - texstats: the texture-statistics distance of ../shared/tools/texstats.py (--texstats; the
    bar's own measure: band magnitudes' autocorrelation, neighbouring bands' correlations, band
    skewness and kurtosis on a log-Gabor bank, after Portilla and Simoncelli 2000) of the defaults'
    render, of `--structure 0`'s and of the peer's (its tiling_and_blending()), against the
    example, and its floor (the distance between the example's two halves). Images are compared
    as stored: 8-bit display-referred (the renders' --preview).
  - gain: how far the defaults go from `--structure 0` to the peer, (s0 - defaults) / (s0 - peer).
  - lsd_db: the log-spectral distance of the luminance (docs/method.md, M8: Welch, Hann, 50%
    overlap, blocks of 64, 32 under 256 px), scene-linear; adsn_db the same of the asymptotic
    discrete spot noise of the example (the random-phase texture with exactly its periodogram,
    Galerne et al. 2011), the ideal random phase; for the defaults and `--structure 0`.
  - ks: per channel, the KS distance between the output's and the example's histograms (both
    CDFs at the midpoints between the example's distinct values: an 8-bit example is a histogram
    on its codes); var_ratio of the luminance; outside_pct, pixels outside the example's range by
    more than 1% of it.
  - kb: the model's size beside the example file's; analyse_s; choice: what `--structure auto`
    chose (the model's `info` line).
--sheets also writes OUT_DIR/NAME_sheet.png: the example, the defaults' render, `--structure 0`'s
and the peer's (4x the side each), and the defaults at 8x the side, to look at.

The category (structured or stochastic) is from the file name (STRUCTURED below). Needs
Debian's /usr/bin/python3 with python3-numpy, python3-scipy and python3-openimageio.
"""
import json
import os
import subprocess
import sys
import time

import numpy as np
import OpenImageIO as oiio

# Structured examples: features to keep whole (stones, bricks, tiles, planks, weaves, veins).
STRUCTURED = ("brick", "tiles", "paving", "stone_wall", "cobblestone", "roof", "wood", "wicker", "fabric",
              "marble", "onyx", "plaster_over_brick")


def srgb_to_linear(v):
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def read(path):
    inp = oiio.ImageInput.open(path)
    if inp is None:
        sys.exit(f"measure_fidelity: cannot read {path}: {oiio.geterror()}")
    spec = inp.spec()
    a = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT).reshape(spec.height, spec.width, spec.nchannels)
    inp.close()
    return a


def stored(path):
    """The image as stored (8-bit display-referred values in [0, 1]), grey or RGB."""
    a = read(path).astype(np.float64)
    return a[..., 0] if a.shape[2] == 1 else a[..., :3]


def welch_psd(img, n):
    h, w = img.shape
    step = n // 2
    win = np.outer(np.hanning(n + 1)[:-1], np.hanning(n + 1)[:-1])
    acc = np.zeros((n, n))
    cnt = 0
    for y in range(0, h - n + 1, step):
        for x in range(0, w - n + 1, step):
            b = img[y:y + n, x:x + n]
            b = (b - b.mean()) * win
            acc += np.abs(np.fft.fft2(b)) ** 2
            cnt += 1
    return acc / cnt / (win ** 2).sum()


def lsd(example, out):
    n = 32 if min(example.shape) < 256 else 64
    pi, po = welch_psd(example, n), welch_psd(out, n)
    pi[0, 0] = po[0, 0] = 0
    e = 1e-3 * pi.mean()
    d = 10 * np.log10((po + e) / (pi + e))
    m = np.ones_like(pi, bool)
    m[0, 0] = False
    return float(np.sqrt((pi[m] * d[m] ** 2).sum() / pi[m].sum()))


def adsn(example, size, seed=3):
    """Asymptotic discrete spot noise of `example` (2D, linear) on size x size: white noise
    convolved with the mean-free example / sqrt(its area), periodically."""
    h, w = example.shape
    canvas = np.zeros((max(size, h), max(size, w)))
    canvas[:h, :w] = example - example.mean()
    noise = np.random.default_rng(seed).standard_normal(canvas.shape)
    out = np.real(np.fft.ifft2(np.fft.fft2(canvas) * np.fft.fft2(noise))) / np.sqrt(h * w)
    return out[:size, :size] + example.mean()


def ks(e, o):
    u = np.unique(e)
    edges = (u[1:] + u[:-1]) / 2
    fe = np.searchsorted(np.sort(e.ravel()), edges) / e.size
    fo = np.searchsorted(np.sort(o.ravel()), edges) / o.size
    return float(np.abs(fe - fo).max()) if edges.size else 0.0


def luminance(a):
    return a if a.ndim == 2 else 0.2126 * a[..., 0] + 0.7152 * a[..., 1] + 0.0722 * a[..., 2]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode:
        sys.exit(" ".join(cmd) + "\n" + r.stderr)
    return r.stdout


def write_png(a, path):
    a = np.clip(a, 0, 1)
    a = a[..., None] if a.ndim == 2 else a
    oiio.ImageBuf(np.ascontiguousarray(a, dtype=np.float32)).write(path, "uint8")


def upscale(a, size):
    """Nearest-neighbour to size x size (the example beside 4x renders, at the texel scale)."""
    h, w = a.shape[:2]
    ys = (np.arange(size) * h // size)
    xs = (np.arange(size) * w // size)
    return a[ys][:, xs]


def measure(lrp, out, ts, path, sheets):
    name = os.path.splitext(os.path.basename(path))[0]
    ex8 = stored(path)
    side = max(ex8.shape[:2])
    size = min(4 * side, 1024)
    res = {"texture": name, "category": "structured" if name.startswith(STRUCTURED) else "stochastic",
           "size": f"{ex8.shape[1]}x{ex8.shape[0]}", "colour": ex8.ndim == 3, "example_kb": os.path.getsize(path) / 1024}
    ex_lin = srgb_to_linear(ex8)
    renders = {}
    for tag, extra in (("defaults", []), ("s0", ["--structure", "0"])):
        model = f"{out}/{name}_{tag}.lrp"
        t0 = time.time()
        summary = run([lrp, "analyze", path, "-o", model] + extra)
        res[f"analyse_s_{tag}"] = round(time.time() - t0, 2)
        res[f"kb_{tag}"] = round(os.path.getsize(model) / 1024, 1)
        if tag == "defaults":
            res["choice"] = next((l.split("chosen", 1)[1].strip() for l in run([lrp, "info", model]).splitlines()
                                  if l.strip().startswith("chosen")), "")
        exr, png = f"{out}/{name}_{tag}.exr", f"{out}/{name}_{tag}.png"
        run([lrp, "render", model, "-o", exr, "--size", f"{size}x{size}", "--seed", "1", "--preview", png])
        o = read(exr).astype(np.float64)
        o = o[..., 0] if o.shape[2] == 1 else o[..., :3]
        if o.ndim == 2 and ex_lin.ndim == 3:
            e = luminance(ex_lin)
        else:
            e = ex_lin
        chans = [(e, o)] if o.ndim == 2 else [(e[..., c], o[..., c]) for c in range(3)]
        res[f"ks_{tag}"] = [round(ks(a, b), 4) for a, b in chans]
        rng = [(a.min(), a.max()) for a, _ in chans]
        res[f"outside_pct_{tag}"] = round(100 * float(np.mean([np.mean((b < lo - 0.01 * (hi - lo)) | (b > hi + 0.01 * (hi - lo)))
                                                           for (a, b), (lo, hi) in zip(chans, rng)])), 3)
        ey, oy = luminance(e), luminance(o)
        res[f"lsd_db_{tag}"] = round(lsd(ey, oy), 3)
        res[f"var_ratio_{tag}"] = round(float(oy.var() / ey.var()), 3)
        renders[tag] = stored(png)
        res[f"texstats_{tag}"] = round(ts.distance(ex8, renders[tag]), 4)
    res["adsn_db"] = round(lsd(luminance(ex_lin), adsn(luminance(ex_lin), size)), 3)
    peer = ts.tiling_and_blending(ex8, size, size, seed=7)
    res["texstats_peer"] = round(ts.distance(ex8, peer), 4)
    res["floor"] = round(ts.floor(ex8), 4)
    span = res["texstats_s0"] - res["texstats_peer"]
    res["gain"] = round((res["texstats_s0"] - res["texstats_defaults"]) / span, 3) if span > 0 else None
    if sheets:
        big = min(8 * side, 2048)
        model = f"{out}/{name}_defaults.lrp"
        run([lrp, "render", model, "-o", f"{out}/{name}_8x.exr", "--size", f"{big}x{big}", "--seed", "2", "--preview",
             f"{out}/{name}_8x.png"])
        row = [upscale(ex8, size), renders["defaults"], renders["s0"], peer]
        row = [np.repeat(r[..., None], 3, 2) if r.ndim == 2 else r for r in row]
        top = np.concatenate(row, axis=1)
        eight = stored(f"{out}/{name}_8x.png")
        eight = np.repeat(eight[..., None], 3, 2) if eight.ndim == 2 else eight
        eight = upscale(eight, top.shape[1]) if eight.shape[1] != top.shape[1] else eight
        write_png(np.concatenate([top, eight[: top.shape[0]]], axis=0), f"{out}/{name}_sheet.png")
    return res


def table(rows):
    head = ("| texture | category | size | example KB | model KB | auto chose | texstats defaults | s0 | peer | floor | gain "
            "| LSD defaults / s0 / ADSN dB | KS defaults (max) | KS s0 (max) | var defaults / s0 |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        choice = r["choice"].split(";")[0].replace("auto: ", "")
        choice = choice.split(",")[0]
        lines.append(f"| {r['texture']} | {r['category']} | {r['size']} | {r['example_kb']:.1f} | {r['kb_defaults']:.1f} "
                     f"| {choice} | {r['texstats_defaults']:.3f} | {r['texstats_s0']:.3f} | {r['texstats_peer']:.3f} "
                     f"| {r['floor']:.3f} | {'-' if r['gain'] is None else format(r['gain'], '.2f')} "
                     f"| {r['lsd_db_defaults']:.2f} / {r['lsd_db_s0']:.2f} / {r['adsn_db']:.2f} "
                     f"| {max(r['ks_defaults']):.3f} | {max(r['ks_s0']):.3f} "
                     f"| {r['var_ratio_defaults']:.2f} / {r['var_ratio_s0']:.2f} |")
    for cat in ("structured", "stochastic"):
        sel = [r for r in rows if r["category"] == cat]
        if not sel:
            continue
        mean = lambda k: float(np.mean([r[k] for r in sel]))
        gains = [r["gain"] for r in sel if r["gain"] is not None]
        lines.append(f"| **{cat} mean ({len(sel)})** | | | | {mean('kb_defaults'):.1f} | | {mean('texstats_defaults'):.3f} "
                     f"| {mean('texstats_s0'):.3f} | {mean('texstats_peer'):.3f} | {mean('floor'):.3f} "
                     f"| min {min(gains) if gains else float('nan'):.2f} | {mean('lsd_db_defaults'):.2f} / {mean('lsd_db_s0'):.2f} "
                     f"/ {mean('adsn_db'):.2f} | | | |")
    return "\n".join(lines)


def main(argv):
    args = [a for a in argv if not a.startswith("--")]
    if len(args) < 3:
        sys.exit(__doc__)
    ts_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "tools", "texstats.py")
    sheets = "--sheets" in argv
    if "--texstats" in argv:
        i = argv.index("--texstats")
        ts_path = argv[i + 1]
        args.remove(ts_path)
    if not os.path.exists(ts_path):
        sys.exit(f"measure_fidelity: texstats.py not found at {ts_path} (--texstats PATH)")
    sys.path.insert(0, os.path.dirname(os.path.abspath(ts_path)))
    import texstats as ts
    lrp, out = args[0], args[1]
    os.makedirs(out, exist_ok=True)
    rows = []
    for path in args[2:]:
        r = measure(lrp, out, ts, path, sheets)
        rows.append(r)
        print(json.dumps(r), flush=True)
    print(table(rows))


if __name__ == "__main__":
    main(sys.argv[1:])
