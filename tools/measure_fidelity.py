# SPDX-License-Identifier: BSD-3-Clause
"""What a render keeps of its example, per texture (issue #13): analyse with the given options,
render 1024 x 1024 at scale 1, and compare with the example in scene-linear values: the share of
pixels outside the example's range by more than 1% of it (per channel), of negative pixels, the
KS distance between the histograms (per channel; both CDFs at the midpoints between the example's
distinct values, since an 8-bit example is a histogram on its codes), the LSD of the luminance
(docs/method.md, M8: Welch, Hann, 50% overlap, blocks of 64, 32 under 256 px), the variance ratio
and the model's size. One JSON line per texture.

  /usr/bin/python3 tools/measure_fidelity.py LRPNOISE OUT_DIR TAG "ANALYZE OPTIONS" IMAGE...
  e.g. tools/measure_fidelity.py build/cli/lrpnoise /tmp/m default "" data/*.png data/textures/*.png

The examples are read as 8-bit sRGB (the bundled ones are) and decoded with the sRGB curve.
"""
import json
import os
import subprocess
import sys
import time

import numpy as np
import OpenImageIO as oiio

LRP = OUT = None

def srgb_to_linear(v):
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)

def read(path):
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    a = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT).reshape(spec.height, spec.width, spec.nchannels)
    inp.close()
    return a

def example_linear(path):
    a = read(path)
    a = a[..., :3] if a.shape[2] >= 3 else a[..., :1]
    return srgb_to_linear(a)

def welch_psd(img, n):
    h, w = img.shape
    step = n // 2
    win = np.outer(np.hanning(n + 1)[:-1], np.hanning(n + 1)[:-1])
    acc = np.zeros((n, n)); cnt = 0
    for y in range(0, h - n + 1, step):
        for x in range(0, w - n + 1, step):
            b = img[y:y + n, x:x + n]
            b = (b - b.mean()) * win
            acc += np.abs(np.fft.fft2(b)) ** 2; cnt += 1
    return acc / cnt / (win ** 2).sum()

def lsd(example, out):
    n = 32 if min(example.shape) < 256 else 64
    pi, po = welch_psd(example, n), welch_psd(out, n)
    pi[0, 0] = po[0, 0] = 0
    e = 1e-3 * pi.mean()
    d = 10 * np.log10((po + e) / (pi + e))
    m = np.ones_like(pi, bool); m[0, 0] = False
    return float(np.sqrt((pi[m] * d[m] ** 2).sum() / pi[m].sum()))

def ks(e, o):
    # The example is a histogram on its distinct values (8-bit codes): both CDFs are compared at
    # the midpoints between consecutive distinct example values (a tie group of 8% of the pixels
    # would otherwise count as a KS distance of up to 8% against any continuous output).
    u = np.unique(e)
    edges = (u[1:] + u[:-1]) / 2
    fe = np.searchsorted(np.sort(e.ravel()), edges) / e.size
    fo = np.searchsorted(np.sort(o.ravel()), edges) / o.size
    return float(np.abs(fe - fo).max())

def luminance(a):
    return a[..., 0] if a.shape[2] == 1 else 0.2126 * a[..., 0] + 0.7152 * a[..., 1] + 0.0722 * a[..., 2]

def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode: sys.exit(" ".join(cmd) + "\n" + r.stderr)
    return r.stdout

def measure(path, tag, extra, size=1024):
    name = os.path.splitext(os.path.basename(path))[0]
    model = f"{OUT}/{name}_{tag}.lrp"; exr = f"{OUT}/{name}_{tag}.exr"
    t0 = time.time(); summary = run([LRP, "analyze", path, "-o", model] + extra).strip(); ta = time.time() - t0
    run([LRP, "render", model, "-o", exr, "--size", f"{size}x{size}"])
    ex = example_linear(path); out = read(exr)
    grey = out.shape[2] == 1
    if grey and ex.shape[2] == 3: ex = luminance(ex)[..., None]
    res = {"texture": name, "tag": tag, "kb": os.path.getsize(model) / 1024, "analyse_s": ta}
    per = []
    outside = 0
    for c in range(out.shape[2]):
        e, o = ex[..., c], out[..., c]
        outside += np.count_nonzero((o < e.min() - 0.01 * (e.max() - e.min())) | (o > e.max() + 0.01 * (e.max() - e.min())))
        per.append(ks(e, o))
    res["outside_pct"] = 100 * outside / out[..., 0].size / out.shape[2]
    res["negative_pct"] = 100 * np.count_nonzero(out < 0) / out.size
    res["ks"] = per
    ey, oy = luminance(ex), luminance(out)
    res["lsd_db"] = lsd(ey, oy)
    res["var_ratio"] = float(oy.var() / ey.var())
    res["summary"] = summary
    return res

if __name__ == "__main__":
    if len(sys.argv) < 6:
        sys.exit(__doc__)
    LRP, OUT, tag, extra = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split()
    os.makedirs(OUT, exist_ok=True)
    for p in sys.argv[5:]:
        print(json.dumps(measure(p, tag, extra)), flush=True)
