# SPDX-License-Identifier: BSD-3-Clause
"""Command tests of `lrpnoise`: real runs of the executable on real files.

Run as: /usr/bin/python3 cli_test.py LRPNOISE DATA_DIR [unittest args]
(Debian's python3 has numpy and the OpenImageIO bindings.)
"""
import json
import re
import os
import resource
import signal
import stat
import struct
import subprocess
import sys
import time
import unittest
import zlib

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "support"))
import model_cache  # noqa: E402
from image_files import TempDirCase, read_channels, read_pixels, write_image  # noqa: E402
from model_edit import rewrite_model  # noqa: E402
import command_case  # noqa: E402
from command_case import Case, palette_png, run  # noqa: E402

def wait_for_render(proc, folder, timeout=60):
    """Returns once `proc` renders: its temporary output exists (the EXR is open; a process still
    loading its libraries, half a second here and more on a loaded machine, is not interrupted
    mid-render but at start-up)."""
    end = time.time() + timeout
    while time.time() < end and proc.poll() is None:
        if any(".tmp" in f for f in os.listdir(folder)):
            time.sleep(0.3)  # into the first band
            return
        time.sleep(0.02)
    raise AssertionError("the render did not start")


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def grey_png_bomb(path, side, rows=None):
    """A flat grey 8-bit PNG of side x side that compresses to almost nothing (a decompression
    bomb); `rows` < side writes only that many rows (a file whose header lies)."""
    z = zlib.compressobj(9)
    row = b"\0" + b"\x80" * side
    idat = b"".join(z.compress(row) for _ in range(side if rows is None else rows)) + z.flush()
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", side, side, 8, 0, 0, 0, 0)) +
                png_chunk(b"IDAT", idat) + png_chunk(b"IEND", b""))


def srgb_encode(x):
    x = np.clip(x, 0, None)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


class AnalyzeErrors(Case):
    def test_missing_input(self):
        out = self.path("o.lrp")
        self.assertFails(run("analyze", self.path("nope.png"), "-o", out), "nope.png",
                         "does not exist", output=out)

    def test_directory_and_non_image(self):
        out = self.path("o.lrp")
        self.assertFails(run("analyze", self.dir, "-o", out), "not a regular file", output=out)
        text = self.path("notes.png")
        with open(text, "w") as f:
            f.write("this is not an image\n" * 20)
        self.assertFails(run("analyze", text, "-o", out), "notes.png", output=out)

    def test_too_small(self):
        small = self.path("small.exr")
        write_image(small, np.random.default_rng(1).random((12, 40)))
        out = self.path("o.lrp")
        self.assertFails(run("analyze", small, "-o", out), "12", "smaller", output=out)

    def test_constant(self):
        flat = self.path("flat.png")
        write_image(flat, np.full((64, 64), 0.5), "uint8")
        out = self.path("o.lrp")
        self.assertFails(run("analyze", flat, "-o", out), "constant", output=out)

    def test_nan_and_inf(self):
        for bad in (np.nan, np.inf, -np.inf):
            img = np.random.default_rng(2).random((64, 64))
            img[5, 9] = bad
            src = self.path("bad.exr")
            write_image(src, img)
            out = self.path("o.lrp")
            self.assertFails(run("analyze", src, "-o", out), "(9, 5)", "NaN or infinite",
                             output=out)

    def test_option_ranges(self):
        brick = os.path.join(DATA, "brick.png")
        out = self.path("o.lrp")
        for args, word in ((["--cosines", "0"], "--cosines"), (["--cosines", "-3"], "--cosines"),
                           (["--cosines", "100000"], "--cosines"),
                           (["--cosines", "abc"], "--cosines"), (["--strata", "0"], "--strata"),
                           (["--strata", "99"], "--strata"), (["--seed", "x"], "--seed"),
                           (["--delta-scale", "0"], "--delta-scale"),
                           (["--structure", "-0.1"], "--structure"),
                           (["--structure", "1.5"], "--structure"),
                           (["--structure", "abc"], "--structure"),
                           (["--colors", "0"], "--colors"), (["--colors", "17"], "--colors"),
                           (["--colors", "x"], "--colors"),
                           (["--max-kb", "0"], "--max-kb"), (["--max-kb", "-5"], "--max-kb"),
                           (["--max-kb", "nan"], "--max-kb"), (["--max-kb", "1e7"], "--max-kb"),
                           (["--histogram", "yes"], "--histogram"), (["--histogram", ""], "--histogram"),
                           (["--in-colorspace", "NoSuchSpace"], "NoSuchSpace")):
            self.assertFails(run("analyze", brick, "-o", out, *args), word, output=out)
            if word in ("--max-kb", "--histogram"):
                self.assertEqual(run("analyze", brick, "-o", out, *args).returncode, 2)

    def test_unwritable_output(self):
        out = os.path.join(self.dir, "missing-dir", "o.lrp")
        self.assertFails(run("analyze", os.path.join(DATA, "brick.png"), "-o", out),
                         "missing-dir", output=out)


class Histogram(Case):
    """Issue #13: the example's value distribution and the size budget, through the command."""

    def test_values_stay_in_the_example_range(self):
        # A dark example with sparse bright specks: skewed, non-negative.
        rng = np.random.default_rng(5)
        img = 0.02 + 0.03 * rng.random((96, 96))
        img[rng.random((96, 96)) < 0.03] = 0.9
        src = self.path("specks.exr")
        write_image(src, img)
        for hist, inside in (("on", True), ("off", False)):
            model, out = self.path("s_%s.lrp" % hist), self.path("s_%s.exr" % hist)
            r = run("analyze", src, "-o", model, "--structure", "0", "--histogram", hist)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("histogram kept" if hist == "on" else "Gaussian values", r.stdout)
            self.assertEqual(run("render", model, "-o", out, "--size", "256x256").returncode, 0)
            px = read_pixels(out)[0][:, :, 0]
            outside = np.mean((px < img.min() - 1e-6) | (px > img.max() + 1e-6))
            print("[histogram] %s: %.2f%% of the pixels outside the example's range, min %.4f (example %.4f)"
                  % (hist, 100 * outside, px.min(), img.min()), file=sys.stderr)
            if inside:
                self.assertEqual(outside, 0.0)
            else:
                self.assertGreater(outside, 0.01)  # Gaussian values: what the table is for

    def test_auto_weakens_a_table_that_costs_the_spectrum(self):
        # brick.png at r = 0: its whole table would cost over a decibel of spectrum (mortar
        # against brick); auto weakens it and says so, `on` keeps it whole. The weakened table
        # spreads the values towards the Gaussian: the histogram moves from the example's
        # (KS against the example's values) but less than Gaussian values do.
        src = os.path.join(DATA, "brick.png")
        ex = read_pixels(src)[0][:, :, 0].astype(np.float64)
        ex = np.where(ex <= 0.04045, ex / 12.92, ((ex + 0.055) / 1.055) ** 2.4)
        ks = {}
        for hist in ("auto", "on", "off"):
            model, out = self.path("b_%s.lrp" % hist), self.path("b_%s.exr" % hist)
            r = run("analyze", src, "-o", model, "--structure", "0", "--histogram", hist)
            self.assertEqual(r.returncode, 0, r.stderr)
            if hist == "auto":
                self.assertRegex(r.stdout, r"value table at \d+% \(\d+% at r = 0: where the noise carries the example")
            else:
                self.assertNotIn("value table at", r.stdout)
            # Twice the example's side: a smaller render samples too few bricks for its histogram.
            self.assertEqual(run("render", model, "-o", out, "--size", "1024x1024").returncode, 0)
            px = np.sort(read_pixels(out)[0][:, :, 0].ravel())
            grid = np.quantile(ex, np.linspace(0.01, 0.99, 99))
            ks[hist] = float(np.abs(np.searchsorted(px, grid) / px.size - np.searchsorted(np.sort(ex.ravel()), grid) / ex.size).max())
        print("[histogram] brick at r = 0: KS auto %.3f, on %.3f, off %.3f" % (ks["auto"], ks["on"], ks["off"]), file=sys.stderr)
        # (One 1024^2 render holds few of brick.png's largest scales: the whole table's KS is a
        # few hundredths by the seed alone, 0.002 to 0.04.)
        self.assertLess(ks["on"], 0.5 * ks["auto"])
        self.assertLess(ks["auto"], ks["off"])

    def test_two_values_stay_two_values(self):
        # A mask: the table keeps its two values, finite and in order, and the render shows them
        # (point samples at the levels, between them only where the noise crosses).
        img = np.where(np.add.outer(np.arange(64), np.arange(64)) % 16 < 5, 1.0, 0.0)
        src = self.path("mask.exr")
        write_image(src, img)
        model, out = self.path("mask.lrp"), self.path("mask.exr")
        self.assertEqual(run("analyze", src, "-o", model, "--structure", "0").returncode, 0)
        self.assertEqual(run("render", model, "-o", out, "--size", "128x128").returncode, 0)
        px = read_pixels(out)[0][:, :, 0]
        self.assertTrue(np.isfinite(px).all())
        self.assertGreaterEqual(px.min(), 0.0)
        self.assertLessEqual(px.max(), 1.0)
        self.assertGreater(np.mean((px == 0.0) | (px == 1.0)), 0.5)

    def test_budget_is_kept_and_reported(self):
        # grass.png (512^2, a 213 KB PNG): its structure raster of the example's size deflates to
        # about 230 KB.
        out = self.path("g.lrp")
        r = run("analyze", os.path.join(DATA, "grass.png"), "-o", out, "--structure", "0.95")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertLessEqual(os.path.getsize(out), 256 * 1024)
        self.assertIn("of the 256 KB budget", r.stdout)
        self.assertIn("grass.png (212.8 KB)", r.stdout)  # beside the example's own size
        out = self.path("g64.lrp")
        r = run("analyze", os.path.join(DATA, "grass.png"), "-o", out, "--structure", "0.95", "--max-kb", "64")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertLessEqual(os.path.getsize(out), 64 * 1024)
        self.assertIn("of the 64 KB budget: structure raster every", r.stdout)  # what the budget gave up
        small = self.path("s.lrp")
        r = run("analyze", os.path.join(DATA, "grass.png"), "-o", small, "--max-kb", "24")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertLessEqual(os.path.getsize(small), 24 * 1024)


class Report(Case):
    """analyze --report: the contact sheet (cli/report.h)."""

    def test_sheet_layout_and_the_example_panel(self):
        src = os.path.join(DATA, "textures", "rust_peeling_96.png")
        model, sheet = self.path("r.lrp"), self.path("sheet.png")
        r = run("analyze", src, "-o", model, "--report", sheet)
        self.assertEqual(r.returncode, 0, r.stderr)
        px, spec = read_pixels(sheet)
        self.assertEqual(spec.format, oiio.UINT8)
        self.assertEqual(spec.nchannels, 3)
        # 96 px panels shown at 192: rows of 3 (192, 192, 384 px), 4 (192 each), the spectra and
        # histograms (256 x 256, 256 x 160) and 8 x 8 example sides at half scale (384 x 384), 8 px
        # apart, each under an 18 px label band; above them, what auto chose in 18 px lines.
        rows = 8 + (18 + 384 + 8) + (18 + 192 + 8) + (18 + 256 + 8) + (18 + 384 + 8)
        self.assertEqual(spec.width, 8 + 4 * (192 + 8))
        notes, extra = divmod(spec.height - rows, 18)
        self.assertEqual(extra, 0)
        self.assertIn(notes, (1, 2, 3))
        top = 8 + 18 * notes + 18
        # The first panel is the example through the display transform (sRGB: the file's own
        # codes back), magnified twice.
        example = read_pixels(src)[0]
        panel = px[top:top + 192:2, 8:8 + 192:2, :]
        self.assertLess(float(np.abs(panel - example).max()), 2.5 / 255)
        # The render panels differ from the example and from each other (the layers).
        same = px[top:top + 192, 208:208 + 192, :]
        structure = px[top + 384 + 8 + 18:top + 384 + 8 + 18 + 192, 8:8 + 192, :]
        self.assertGreater(float(np.abs(same - panel.repeat(2, 0).repeat(2, 1)).mean()), 0.02)
        self.assertGreater(float(np.abs(same - structure).mean()), 0.02)
        # The wide panel shows texture, as much of it as the render panel.
        wide = px[rows - 8 - 384 + 18 * notes:rows - 8 + 18 * notes, 8:8 + 384, :]
        self.assertGreater(float(wide.std()), 0.5 * float(same.std()))

    def test_bad_report_paths(self):
        src = os.path.join(DATA, "brick.png")
        out = self.path("m.lrp")
        self.assertFails(run("analyze", src, "-o", out, "--report", out), "--report", output=out)
        self.assertFails(run("analyze", src, "-o", out, "--report", src), "brick.png", output=out)
        missing = os.path.join(self.dir, "no-such-dir", "s.png")
        self.assertFails(run("analyze", src, "-o", out, "--report", missing), "no-such-dir", output=out)


class RenderErrors(Case):
    def test_bad_sizes_and_views(self):
        model = self.model()
        out = self.path("o.exr")
        cases = [(["--size", "0x10"], "zero side"), (["--size", "-5x10"], "not WxH"),
                 (["--size", "abcx10"], "not WxH"), (["--size", "64"], "not WxH"),
                 (["--size", "2000000x16"], "too large"),
                 (["--size", "99999999999999999999x16"], "not WxH"),
                 (["--size", "64x64", "--scale", "0"], "--scale"),
                 (["--size", "64x64", "--scale", "-2"], "--scale"),
                 (["--size", "64x64", "--scale", "nan"], "--scale"),
                 (["--size", "64x64", "--origin", "1"], "--origin"),
                 (["--size", "64x64", "--origin", "1,inf"], "--origin"),
                 (["--size", "64x64", "--origin", "2e9,0"], "beyond"),
                 (["--size", "64x64", "--threads", "-1"], "--threads"),
                 (["--size", "64x64", "--seed", "-1"], "--seed"),
                 (["--size", "64x64", "--seed", "5000000000"], "--seed"),
                 (["--size", "64x64", "--layer", "bricks"], "--layer"),
                 (["--size", "64x64", "--layer", ""], "--layer"),
                 (["--size", "64x64", "--turbulence", "-1"], "--turbulence"),
                 (["--size", "64x64", "--turbulence", "nan"], "--turbulence"),
                 (["--size", "64x64", "--turbulence", "x"], "--turbulence"),
                 (["--size", "64x64", "--out-colorspace", "NoSuchSpace"], "NoSuchSpace")]
        for args, word in cases:
            with self.subTest(args=args):
                self.assertFails(run("render", model, "-o", out, *args), word, output=out)
        # --gpu-device without --engine gpu used to be ignored: a usage error.
        for command in (["render", model, "-o", out], ["bench", model]):
            r = run(*command, "--size", "8x8", "--gpu-device", 0)
            self.assertFails(r, "--gpu-device", "--engine gpu", output=out)
            self.assertEqual(r.returncode, 2)

    def test_bad_models(self):
        with open(self.model(), "rb") as f:
            good = f.read()
        out = self.path("o.exr")
        variants = {"empty.lrp": (b"", "empty file"),
                    "trunc.lrp": (good[:len(good) // 2], "truncated"),
                    "corrupt.lrp": (good[:200] + bytes([good[200] ^ 1]) + good[201:], "checksum"),
                    "version.lrp": (good[:8] + b"\x07" + good[9:], "version 7"),
                    "text.lrp": (b"P3 not a model at all, just text" * 4, "magic")}
        for name, (data, word) in variants.items():
            p = self.path(name)
            with open(p, "wb") as f:
                f.write(data)
            with self.subTest(model=name):
                self.assertFails(run("render", p, "-o", out, "--size", "32x32"), name, word,
                                 output=out)
                self.assertFails(run("info", p), name, word)
        self.assertFails(run("render", self.path("none.lrp"), "-o", out, "--size", "8x8"),
                         "none.lrp", output=out)

    def test_output_must_be_exr(self):
        model = self.model()
        out = self.path("o.png")
        self.assertFails(run("render", model, "-o", out, "--size", "16x16"), "o.png", ".exr",
                         output=out)

    def test_unwritable_output(self):
        model = self.model()
        out = os.path.join(self.dir, "no-such-dir", "o.exr")
        self.assertFails(run("render", model, "-o", out, "--size", "16x16"), "no-such-dir",
                         output=out)

    def test_interrupted_render_leaves_nothing(self):
        model = self.model()
        out = self.path("big.exr")
        proc = subprocess.Popen([LRPNOISE, "render", model, "-o", out, "--size", "8192x8192"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wait_for_render(proc, self.dir)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("interrupted", err)
        self.assertFalse(os.path.exists(out))
        self.assertEqual([f for f in os.listdir(self.dir) if ".tmp" in f], [])


class Colour(Case):
    def test_colour_model_renders_rgb_from_its_palette(self):
        src = self.path("pal.png")
        palette_png(src)
        model = self.path("pal.lrp")
        r = run("analyze", src, "-o", model, "--colors", "4")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("4 colours", r.stdout)
        info = run("info", model).stdout
        self.assertIn("palette        4 colours", info)
        self.assertIn("index thresholds", info)
        out, prev = self.path("pal.exr"), self.path("pal_preview.png")
        r = run("render", model, "-o", out, "--size", "96x64", "--preview", prev)
        self.assertEqual(r.returncode, 0, r.stderr)
        px, spec = read_pixels(out)
        self.assertEqual(list(spec.channelnames), ["R", "G", "B"])
        self.assertEqual(spec.get_string_attribute("colorspace"), "linear")
        self.assertEqual(spec.get_string_attribute("lrp:colorspace"), "linear")
        # The preview is the display-referred (sRGB) 8-bit version of the same pixels.
        pv, pspec = read_pixels(prev)
        self.assertEqual((pspec.width, pspec.height, pspec.nchannels), (96, 64, 3))
        np.testing.assert_allclose(pv, np.clip(srgb_encode(px), 0, 1), atol=0.5 / 255 + 1e-6)
        # --grey forces one luminance channel.
        grey = self.path("grey.lrp")
        self.assertEqual(run("analyze", src, "-o", grey, "--grey").returncode, 0)
        g = self.path("grey.exr")
        run("render", grey, "-o", g, "--size", "32x32")
        self.assertEqual(read_pixels(g)[1].nchannels, 1)

    def test_reduced_k_is_said(self):
        img = np.zeros((32, 32, 3))
        img[:, :16] = [0.8, 0.2, 0.1]
        img[:, 16:] = [0.1, 0.3, 0.7]
        src = self.path("two.png")
        write_image(src, img, "uint8")
        r = run("analyze", src, "-o", self.path("two.lrp"), "--colors", "5")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("reduced from 5 to 2", r.stderr)

    def test_out_colorspace_and_in_colorspace(self):
        model = self.model("gravel.png", "--structure", "0")
        lin, srgb = self.path("lin.exr"), self.path("srgb.exr")
        run("render", model, "-o", lin, "--size", "40x40")
        r = run("render", model, "-o", srgb, "--size", "40x40", "--out-colorspace", "sRGB")
        self.assertEqual(r.returncode, 0, r.stderr)
        a, _ = read_pixels(lin)
        b, spec = read_pixels(srgb)
        self.assertEqual(spec.get_string_attribute("colorspace"), "sRGB")
        # OCIO's sRGB is the moncurve (gamma 2.4, offset 0.055), whose linear segment has slope
        # 12.9232 where IEC 61966-2-1 rounds it to 12.92: equal to 2e-5 for values >= 0, and to
        # 0.03% below 0 (random-phase noise can undershoot 0 in linear).
        pos = a >= 0
        np.testing.assert_allclose(b[pos], srgb_encode(a[pos]), atol=2e-5)
        np.testing.assert_allclose(b[~pos], 12.9232102 * a[~pos], rtol=1e-5, atol=1e-6)
        # Declaring the 8-bit input linear skips the sRGB decode: a higher mean.
        m2 = self.path("as_linear.lrp")
        run("analyze", os.path.join(DATA, "gravel.png"), "-o", m2, "--structure", "0",
            "--in-colorspace", "linear")
        mean = lambda m: float(run("info", m).stdout.split("mean ")[1].split(",")[0])
        self.assertGreater(mean(m2), mean(model) * 1.5)

    def test_ocio_environment(self):
        model = self.model("grass.png", "--structure", "0")
        shipped = os.path.join(os.path.dirname(DATA), "data", "ocio", "config.ocio")
        a, b = self.path("a.exr"), self.path("b.exr")
        env = dict(os.environ)
        env.pop("OCIO", None)
        subprocess.run([LRPNOISE, "render", model, "-o", a, "--size", "48x48", "--out-colorspace",
                        "sRGB"], env=env, check=True, capture_output=True)
        env["OCIO"] = shipped
        subprocess.run([LRPNOISE, "render", model, "-o", b, "--size", "48x48", "--out-colorspace",
                        "sRGB"], env=env, check=True, capture_output=True)
        np.testing.assert_array_equal(read_pixels(a)[0], read_pixels(b)[0])
        broken = self.path("broken.ocio")
        with open(broken, "w") as f:
            f.write("ocio_profile_version: 2\ncolorspaces: [ nope\n")
        out = self.path("c.exr")
        for bad in (broken, self.path("missing.ocio")):
            env["OCIO"] = bad
            for args in (["render", model, "-o", out, "--size", "8x8"],
                         ["analyze", os.path.join(DATA, "grass.png"), "-o", self.path("x.lrp")]):
                r = subprocess.run([LRPNOISE, *args], env=env, capture_output=True, text=True)
                self.assertFails(r, "$OCIO", os.path.basename(bad))
                self.assertFalse(os.path.exists(out))
                self.assertFalse(os.path.exists(self.path("x.lrp")))


class Render(Case):
    def test_exr_is_tiled_float_with_metadata(self):
        model = self.model("grass.png", "--cosines", "30", "--seed", "4")
        out = self.path("o.exr")
        r = run("render", model, "-o", out, "--size", "130x70", "--origin", "-20.5,7")
        self.assertEqual(r.returncode, 0, r.stderr)
        px, spec = read_pixels(out)
        self.assertEqual((spec.width, spec.height, spec.nchannels), (130, 70, 1))
        self.assertEqual((spec.tile_width, spec.tile_height), (64, 64))
        self.assertEqual(spec.format, oiio.FLOAT)
        self.assertEqual(spec.get_string_attribute("lrp:seed_text"), "4")  # the model's seed
        self.assertEqual(spec.get_int_attribute("lrp:cosines"), 30)
        self.assertEqual(spec.get_string_attribute("lrp:source"), "grass.png")
        self.assertEqual(list(spec.getattribute("lrp:origin")), [-20.5, 7.0])
        self.assertTrue(np.all(np.isfinite(px)))

    def test_region_equals_crop_and_threads_do_not_matter(self):
        model = self.model()
        full, region, one = self.path("full.exr"), self.path("region.exr"), self.path("one.exr")
        self.assertEqual(run("render", model, "-o", full, "--size", "300x200", "--seed", "9",
                             "--threads", "2").returncode, 0)
        self.assertEqual(run("render", model, "-o", region, "--size", "77x51", "--seed", "9",
                             "--origin", "123,45").returncode, 0)
        self.assertEqual(run("render", model, "-o", one, "--size", "300x200", "--seed", "9",
                             "--threads", "1").returncode, 0)
        a, _ = read_pixels(full)
        b, _ = read_pixels(region)
        c, _ = read_pixels(one)
        np.testing.assert_array_equal(b, a[45:45 + 51, 123:123 + 77])
        np.testing.assert_array_equal(a, c)
        # Seeds matter.
        other = self.path("other.exr")
        run("render", model, "-o", other, "--size", "300x200", "--seed", "10")
        d, _ = read_pixels(other)
        self.assertGreater(np.abs(a - d).mean(), 0.1 * a.std())

    def test_layers_and_turbulence(self):
        # Gaussian values (--histogram off): through a value table (eq. M22) the layers are not
        # additive.
        model = self.model("gravel.png", "--structure", "0.4", "--histogram", "off")
        px = {}
        for layer in ("noise", "structure", "structure+shift", "all"):
            out = self.path(layer + ".exr")
            r = run("render", model, "-o", out, "--size", "96x80", "--layer", layer)
            self.assertEqual(r.returncode, 0, r.stderr)
            px[layer], spec = read_pixels(out)
            self.assertEqual(spec.get_string_attribute("lrp:layer"), layer)
        # The layers are different images, and "all" is noise + shifted structure (mean once).
        self.assertGreater(np.abs(px["structure"] - px["structure+shift"]).mean(), 1e-3)
        mean = float(run("info", model).stdout.split("mean ")[1].split(",")[0])
        np.testing.assert_allclose(px["all"], px["noise"] + px["structure+shift"] - mean,
                                   atol=2e-6)
        # --turbulence 0 is bit-identical to no turbulence; > 0 changes the structure.
        t0, t5 = self.path("t0.exr"), self.path("t5.exr")
        run("render", model, "-o", t0, "--size", "96x80", "--turbulence", "0")
        run("render", model, "-o", t5, "--size", "96x80", "--turbulence", "5")
        a, _ = read_pixels(t0)
        b, _ = read_pixels(t5)
        np.testing.assert_array_equal(a, px["all"])
        self.assertGreater(np.abs(a - b).mean(), 1e-3)

    def test_info_reports_structure(self):
        model = self.model("brick.png", "--structure", "0.3")
        out = run("info", model).stdout
        for word in ("structure: r = 30.0%", "|R| =", "structure raster: 512 x 512 samples", "chosen         r = 0.3 as asked",
                     "shift cells", "KB", "turbulence n_T"):
            self.assertIn(word, out)

    def test_engines_agree_and_bench_reports_json(self):
        model = self.model("brick.png", "--structure", "0.3")
        fast, ref = self.path("fast.exr"), self.path("ref.exr")
        self.assertEqual(run("render", model, "-o", fast, "--size", "70x50").returncode, 0)
        self.assertEqual(run("render", model, "-o", ref, "--size", "70x50", "--engine",
                             "reference").returncode, 0)
        a, spec = read_pixels(fast)
        b, _ = read_pixels(ref)
        self.assertEqual(spec.get_string_attribute("lrp:engine"), "fast")
        sigma = float(run("info", model).stdout.split("std ")[1].split(")")[0])
        self.assertLessEqual(np.abs(a - b).max(), 1e-4 * sigma)
        r = run("bench", model, "--size", "64x64", "--seconds", "0.2", "--threads", "1")
        self.assertEqual(r.returncode, 0, r.stderr)
        j = json.loads(r.stdout.strip().splitlines()[-1])
        for key in ("mpix_per_s", "cosine_terms_per_s", "engine", "threads", "isa", "peak_gflops"):
            self.assertIn(key, j)
        self.assertEqual(j["threads"], 1)
        self.assertGreater(j["mpix_per_s"], 0)
        self.assertGreater(j["peak_gflops"], 0)
        self.assertFails(run("render", model, "-o", fast + "2.exr", "--size", "8x8", "--engine",
                             "turbo"), "--engine")
        self.assertFails(run("bench", model, "--size", "0x8"), "--size")

    def test_bench_memory_is_a_band_at_any_size(self):
        # bench held the whole frame (16384^2 of RGB: 3 GiB) and, with --engine points,
        # 40 bytes a pixel more of positions and footprints: under 1 GiB of address space both
        # failed. A band of 4 M pixels now, and each point batch makes its own positions.
        model = self.model()

        def limit():
            resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))

        for engine, size in (("fast", "16384x16384"), ("points", "8192x4096")):
            r = subprocess.run([LRPNOISE, "bench", model, "--engine", engine, "--size", size, "--seconds", "0.1",
                                "--layer", "noise"], capture_output=True, text=True, timeout=300,
                               stdin=subprocess.DEVNULL, preexec_fn=limit)
            self.assertEqual(r.returncode, 0, engine + ": " + r.stderr)
            j = json.loads(r.stdout.strip().splitlines()[-1])
            self.assertEqual((j["engine"], j["size"]), (engine, size))
            self.assertGreater(j["mpix_per_s"], 0)

    def test_scale_is_texture_units_per_pixel(self):
        # Pixel (i, j) shows origin + (i + 0.5, j + 0.5) * scale: a point-sampled scale-2 render
        # equals every other pixel of a scale-1 render shifted by half a pixel.
        model = self.model()
        s1, s2 = self.path("s1.exr"), self.path("s2.exr")
        run("render", model, "-o", s1, "--size", "128x128", "--origin", "0.5,0.5")
        run("render", model, "-o", s2, "--size", "64x64", "--scale", "2", "--filter", "none")
        a, _ = read_pixels(s1)
        b, _ = read_pixels(s2)
        np.testing.assert_array_equal(b, a[0::2, 0::2])

    def test_filter_box_is_the_default_and_anti_aliases(self):
        # At scale <= 1 the box filter is no filter (eq. M20): the same bits as --filter none.
        model = self.model()
        box, none = self.path("box.exr"), self.path("none.exr")
        for scale in ("1", "0.6"):
            run("render", model, "-o", box, "--size", "96x64", "--scale", scale)
            run("render", model, "-o", none, "--size", "96x64", "--scale", scale, "--filter", "none")
            np.testing.assert_array_equal(read_pixels(box)[0], read_pixels(none)[0])
        # At scale 16, against the mean of 16 x 16 point samples per pixel (a 16x supersampled
        # render): the filtered render is much closer than point sampling, which aliases.
        fine = self.path("fine.exr")
        self.assertEqual(run("render", model, "-o", fine, "--size", "1024x1024", "--filter", "none").returncode, 0)
        truth = read_pixels(fine)[0][:, :, 0].reshape(64, 16, 64, 16).mean((1, 3))
        run("render", model, "-o", box, "--size", "64x64", "--scale", "16")
        r = run("render", model, "-o", none, "--size", "64x64", "--scale", "16", "--filter", "none")
        self.assertEqual(r.returncode, 0, r.stderr)
        a, spec = read_pixels(box)
        b, _ = read_pixels(none)
        self.assertEqual(spec.get_string_attribute("lrp:filter"), "box")
        rms_box = float(np.sqrt(((a[:, :, 0] - truth) ** 2).mean()))
        rms_none = float(np.sqrt(((b[:, :, 0] - truth) ** 2).mean()))
        print("[filter] scale 16 against 16x16 supersampling: RMS box %.4g, none %.4g (truth std %.4g)"
              % (rms_box, rms_none, truth.std()), file=sys.stderr)
        self.assertLess(rms_box, 0.5 * rms_none)
        # Filtered regions are crops, bit for bit.
        full, region = self.path("full.exr"), self.path("region.exr")
        run("render", model, "-o", full, "--size", "200x150", "--scale", "3")
        run("render", model, "-o", region, "--size", "61x47", "--scale", "3", "--origin", "99,60")
        np.testing.assert_array_equal(read_pixels(region)[0], read_pixels(full)[0][20:67, 33:94])
        self.assertFails(run("render", model, "-o", self.path("x.exr"), "--size", "8x8", "--filter", "gauss"),
                         "--filter")

    def test_model_round_trip_and_deterministic_analysis(self):
        m1 = self.model()
        with open(m1, "rb") as f:
            bytes1 = f.read()
        m2 = self.path("m2.lrp")
        self.assertEqual(run("analyze", os.path.join(DATA, "brick.png"), "-o", m2).returncode, 0)
        with open(m2, "rb") as f:
            self.assertEqual(f.read(), bytes1)
        self.assertLess(len(bytes1), 256 * 1024)  # the default budget
        info = run("info", m1)
        self.assertEqual(info.returncode, 0, info.stderr)
        for word in ("512 x 512", "brick.png", "50 asked", "Delta", "energy", "stratum"):
            self.assertIn(word, info.stdout)
        strata = int(re.search(r"channel Y: .*, (\d+) strata", info.stdout).group(1))
        self.assertEqual(len([l for l in info.stdout.splitlines() if l.strip()[:1].isdigit()]), strata)  # a row each

    def test_srgb_input_is_linearised(self):
        # An 8-bit sRGB ramp analysed gives the mean of the decoded (linear) values.
        ramp = np.tile(np.linspace(0, 1, 64), (64, 1))
        src = self.path("ramp.png")
        write_image(src, ramp, "uint8")
        out = self.path("ramp.lrp")
        # The channel's own mean (with a value table the channel is Gaussianised, mean 0).
        self.assertEqual(run("analyze", src, "-o", out, "--histogram", "off").returncode, 0)
        codes = np.round(ramp * 255) / 255
        linear = np.where(codes <= 0.04045, codes / 12.92, ((codes + 0.055) / 1.055) ** 2.4)
        info = run("info", out).stdout
        mean = float(info.split("mean ")[1].split(",")[0])
        self.assertAlmostEqual(mean, linear.mean(), places=3)


# The Aov tests' view: pixel centres between the structure raster's samples (a render from a whole
# origin at scale 1 reads it at its samples, where Catmull-Rom's second derivative jumps and a
# central difference across the sample measures that, not the gradient).
AOV_ORIGIN = (10.25, 20.35)


def central_differences(model, path, args, channel, h=0.01):
    """d/dx and d/dy of one channel of a render, by central differences of renders moved by h."""
    def at(dx, dy):
        out = path + "%g_%g.exr" % (dx, dy)
        r = run("render", model, "-o", out, "--origin", "%r,%r" % (AOV_ORIGIN[0] + dx, AOV_ORIGIN[1] + dy), *args)
        assert r.returncode == 0, r.stderr
        return read_channels(out)[0][channel].astype(np.float64)
    return (at(h, 0) - at(-h, 0)) / (2 * h), (at(0, h) - at(0, -h)) / (2 * h)


class Udim(Case):
    """render --udim: one tiled EXR per tile of a UDIM set (docs/udim.md)."""

    def render_set(self, model, tiles, texels, *extra, name="s"):
        r = run("render", model, "--udim", tiles, "--texels", texels, "-o", self.path(name + ".<UDIM>.exr"), *extra)
        self.assertEqual(r.returncode, 0, r.stderr)
        numbers = set()
        for item in tiles.split(","):
            a, _, b = item.partition("-")
            numbers.update(range(int(a), int(b or a) + 1))
        return {n: read_pixels(self.path("%s.%d.exr" % (name, n))) for n in sorted(numbers)}

    def test_tiles_are_regions_of_one_texture_across_their_borders(self):
        m = self.model()
        for scale in ("1", "0.5"):
            n = 48
            tiles = self.render_set(m, "1001,1002,1011", n, "--scale", scale)
            side = n * float(scale)
            # A render spanning the three: v up, so 1011 sits above 1001 and 1002 to its right.
            r = run("render", m, "--origin", "0,%g" % (-side), "--size", "%dx%d" % (2 * n, 2 * n), "--scale", scale,
                    "-o", self.path("span.exr"))
            self.assertEqual(r.returncode, 0, r.stderr)
            span, _ = read_pixels(self.path("span.exr"))
            self.assertTrue(np.array_equal(tiles[1001][0], span[n:, :n]), scale)
            self.assertTrue(np.array_equal(tiles[1002][0], span[n:, n:]), scale)
            self.assertTrue(np.array_equal(tiles[1011][0], span[:n, :n]), scale)
            # The 2-texel bands across 1001|1002 and 1001/1011, bit for bit.
            band = np.concatenate([tiles[1001][0][:, -1:], tiles[1002][0][:, :1]], axis=1)
            self.assertTrue(np.array_equal(band, span[n:, n - 1:n + 1]))
            band = np.concatenate([tiles[1011][0][-1:, :], tiles[1001][0][:1, :]], axis=0)
            self.assertTrue(np.array_equal(band, span[n - 1:n + 1, :n]))
            px, spec = tiles[1002]
            self.assertEqual((spec.width, spec.height, spec.tile_width), (n, n, 64))
            self.assertEqual(spec.get_int_attribute("lrp:udim"), 1002)
            self.assertEqual(spec.get_int_attribute("lrp:texels"), n)
            self.assertIn("texels %d" % n, spec.get_string_attribute("lrp:render"))
            # Tile 1001 is the render at the origin (x, y) = N s (u, 1 - v).
            r = run("render", m, "--size", "%dx%d" % (n, n), "--scale", scale, "-o", self.path("origin.exr"))
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(np.array_equal(read_pixels(self.path("origin.exr"))[0], tiles[1001][0]))
            # Not a tiling: neighbouring tiles differ.
            self.assertFalse(np.array_equal(tiles[1001][0], tiles[1002][0]))

    def test_texture_system_reads_the_set_through_its_udim_pattern(self):
        m = self.model()
        n = 40
        tiles = self.render_set(m, "1001-1002,1011", n)
        ts = oiio.TextureSystem(False)
        opt = oiio.TextureOpt()
        opt.interpmode = oiio.InterpMode.Closest
        opt.mipmode = oiio.MipMode.NoMIP
        channels = tiles[1002][1].nchannels
        # (u, v) = (1.5, 0.25), at its texel's centre: tile 1002. OIIO numbers a tile's rows down from
        # t = floor(t), so a v-up set is looked up at t = floor(v) + 1 - frac(v) (docs/udim.md).
        for u, v, tile in ((1.5, 0.25, 1002), (0.1, 0.9, 1001), (0.7, 1.3, 1011), (1.96, 0.01, 1002)):
            u += 0.5 / n
            v += 0.5 / n
            t = np.floor(v) + 1.0 - (v - np.floor(v))
            got = ts.texture(self.path("s.<UDIM>.exr"), opt, u, t, 0, 0, 0, 0, channels)
            i = int((u - np.floor(u)) * n)
            j = int((np.floor(v) + 1.0 - v) * n)
            want = tiles[tile][0][j, i, :]
            self.assertTrue(np.array_equal(np.array(got, dtype=np.float32), want), (u, v, tile, got, want))
        self.assertEqual(ts.geterror(), "")

    def test_resume_keeps_complete_tiles_and_redoes_the_others(self):
        m = self.model()
        first = self.render_set(m, "1001-1003", 32)
        keep = os.stat(self.path("s.1001.exr"))
        # 1002 cut to half its length (a farm's killed task), 1003 gone.
        with open(self.path("s.1002.exr"), "r+b") as f:
            f.truncate(os.path.getsize(self.path("s.1002.exr")) // 2)
        os.remove(self.path("s.1003.exr"))
        again = self.render_set(m, "1001-1003", 32, "--resume")
        self.assertEqual(os.stat(self.path("s.1001.exr")).st_mtime_ns, keep.st_mtime_ns)
        for n in (1001, 1002, 1003):
            self.assertTrue(np.array_equal(first[n][0], again[n][0]), n)
        # Another seed is another render: --resume redoes every tile.
        other = self.render_set(m, "1001-1003", 32, "--resume", "--seed", "9")
        self.assertNotEqual(os.stat(self.path("s.1001.exr")).st_mtime_ns, keep.st_mtime_ns)
        self.assertFalse(np.array_equal(other[1001][0], first[1001][0]))

    def test_bad_udim_options(self):
        m = self.model()
        out = self.path("x.<UDIM>.exr")
        for args, words, status in (
                (("--udim", "1001"), ("--udim", "--texels"), 2),
                (("--udim", "999", "--texels", "8"), ("--udim", "999"), 2),
                (("--udim", "1003-1001", "--texels", "8"), ("1003-1001",), 2),
                (("--udim", "1001", "--texels", "0"), ("--texels",), 2),
                (("--udim", "1001", "--texels", "8", "--size", "8x8"), ("--size", "--udim"), 2),
                (("--udim", "1001", "--texels", "8", "--preview", self.path("p.png")), ("--preview",), 2),
                (("--texels", "8",), ("--texels", "--udim"), 2),
                ((), ("--size",), 2)):
            r = run("render", m, "-o", out, *args)
            self.assertFails(r, *words)
            self.assertEqual(r.returncode, status, args)
            self.assertEqual([f for f in os.listdir(self.dir) if f.endswith(".exr")], [], args)
        r = run("render", m, "--udim", "1001", "--texels", "8", "-o", self.path("x.exr"))
        self.assertFails(r, "<UDIM>")


class Aov(Case):
    def check(self, model, colours, step=0.01):
        out = self.path("aov.exr")
        args = ["--size", "80x60", "--aov", "height,gradient,normal", "--bump-scale", "7"]
        r = run("render", model, "-o", out, "--origin", "%r,%r" % AOV_ORIGIN, *args)
        self.assertEqual(r.returncode, 0, r.stderr)
        ch, spec = read_channels(out)
        self.assertEqual(sorted(ch), sorted(colours + ["height", "gradient.X", "gradient.Y", "N.X", "N.Y", "N.Z"]))
        self.assertIn("OpenGL", spec.get_string_attribute("lrp:normal"))
        self.assertAlmostEqual(spec.get_float_attribute("lrp:bump_scale"), 7.0)
        h, gx, gy = ch["height"], ch["gradient.X"], ch["gradient.Y"]
        if colours == ["Y"]:
            np.testing.assert_array_equal(h, ch["Y"])  # a grey model's height is its value
        # The gradient is the height's, against central differences (relative RMS).
        dx, dy = central_differences(model, self.path("d"), args, "height", step)
        err = np.sqrt(((gx - dx) ** 2 + (gy - dy) ** 2).mean() / (gx ** 2 + gy ** 2).mean())
        print("[aov] gradient against central differences of the height: relative RMS %.2e" % err,
              file=sys.stderr)
        self.assertLess(err, 1e-3)
        # The normal: unit length, OpenGL tangent space (+Y up the image, the texture's y down).
        n = np.stack([ch["N.X"], ch["N.Y"], ch["N.Z"]], axis=2).astype(np.float64)
        np.testing.assert_allclose(np.linalg.norm(n, axis=2), 1.0, atol=1e-6)
        np.testing.assert_allclose(n[:, :, 0] / n[:, :, 2], -7 * gx, rtol=1e-4, atol=1e-6)
        np.testing.assert_allclose(n[:, :, 1] / n[:, :, 2], 7 * gy, rtol=1e-4, atol=1e-6)
        # Colour conversion leaves the AOVs as they are (they are data).
        srgb = self.path("srgb.exr")
        self.assertEqual(run("render", model, "-o", srgb, "--origin", "%r,%r" % AOV_ORIGIN, "--out-colorspace", "sRGB",
                             *args).returncode, 0)
        q, _ = read_channels(srgb)
        for name in ch:
            if name in colours:
                self.assertGreater(np.abs(q[name] - ch[name]).max(), 1e-3)
            else:
                np.testing.assert_array_equal(q[name], ch[name])
        # The preview shows the colour channels only.
        png = self.path("p.png")
        self.assertEqual(run("render", model, "-o", self.path("v.exr"), "--preview", png, *args).returncode, 0)
        self.assertEqual(read_pixels(png)[1].nchannels, len(colours))

    def test_grey_height_gradient_and_normal(self):
        # Gaussian values, and through the value table (eq. M22), whose cubic pieces curve more
        # than the cosines: there steps of 1e-3 keep the differences' own error small (float32
        # heights near 0.2 round to 1e-8, 1e-5 of the differences).
        self.check(self.model("brick.png", "--structure", "0.3", "--histogram", "off"), ["Y"])
        self.check(self.model("brick.png", "--structure", "0.3", "--histogram", "on"), ["Y"], step=1e-3)

    def test_colour_height_is_the_index(self):
        src = self.path("pal.png")
        palette_png(src)
        model = self.path("c.lrp")
        self.assertEqual(run("analyze", src, "-o", model).returncode, 0)
        self.check(model, ["R", "G", "B"])

    def test_bad_aovs(self):
        model = self.model()
        out = self.path("o.exr")
        self.assertFails(run("render", model, "-o", out, "--size", "8x8", "--aov", "height,depth"),
                         "--aov", "depth", output=out)
        self.assertFails(run("render", model, "-o", out, "--size", "8x8", "--aov", "normal", "--bump-scale", "0"),
                         "--bump-scale", output=out)


class Isa(Case):
    def render(self, model, out, isa, *args):
        env = dict(os.environ, LRP_ISA=isa)
        return subprocess.run([LRPNOISE, "render", model, "-o", out, *args], capture_output=True, text=True,
                              timeout=300, stdin=subprocess.DEVNULL, env=env)

    def test_every_path_this_cpu_runs_gives_the_same_bits(self):
        model = self.model("brick.png", "--structure", "0.3")
        args = ["--size", "150x100", "--turbulence", "3", "--aov", "height,gradient"]
        ran = {}
        for isa in ("sse2", "avx2", "avx512"):
            for scale in ("1", "3", "20"):
                out = self.path("%s_%s.exr" % (isa, scale))
                r = self.render(model, out, isa, "--scale", scale, *args)
                if r.returncode != 0 and "cannot run" in r.stderr:
                    break  # above this CPU
                self.assertEqual(r.returncode, 0, r.stderr)
                ran.setdefault(isa, []).append(read_pixels(out)[0])
        self.assertIn("sse2", ran)
        print("[isa] paths run here: %s" % ", ".join(ran), file=sys.stderr)
        for isa, images in ran.items():
            for a, b in zip(images, ran["sse2"]):
                np.testing.assert_array_equal(a, b, isa)
        # bench reports the path that ran.
        for isa in ran:
            env = dict(os.environ, LRP_ISA=isa)
            r = subprocess.run([LRPNOISE, "bench", model, "--size", "64x64", "--seconds", "0.1"],
                               capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL)
            self.assertEqual(json.loads(r.stdout.strip().splitlines()[-1])["isa"], isa)

    def test_bad_isa_is_a_one_line_error(self):
        model = self.model()
        out = self.path("o.exr")
        r = self.render(model, out, "avx1024", "--size", "8x8")
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stderr.strip().splitlines(), ["lrpnoise: error: LRP_ISA=avx1024 is not one of avx512, "
                                                         "avx2, sse2"])
        self.assertFalse(os.path.exists(out))


class CliReference(Case):
    """docs/cli.md is the command reference: every command and option of `--help` is in it, and
    nothing else."""

    DOC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "cli.md")

    @staticmethod
    def help_options(text):
        options = set()
        for m in re.finditer(r"^  ((?:-[A-Za-z],)?--[a-z0-9-]+)", text.split("Options:", 1)[-1], re.M):
            options.update(m.group(1).split(","))
        return options - {"-h", "--help"}

    def test_every_command_and_option_is_documented(self):
        with open(self.DOC) as f:
            doc = f.read()
        sections = dict(re.findall(r"^## lrpnoise ([a-z-]+)\n(.*?)(?=^## |\Z)", doc, re.M | re.S))
        r = run("--help")
        self.assertEqual(r.returncode, 0, r.stderr)
        commands = re.findall(r"^  ([a-z-]+) {2,}", r.stdout.split("Subcommands:", 1)[1], re.M)
        self.assertGreaterEqual(len(commands), 5)
        for command in commands:
            with self.subTest(command=command):
                self.assertIn(command, sections, "docs/cli.md has no section for " + command)
                h = run(command, "--help")
                self.assertEqual(h.returncode, 0, h.stderr)
                documented = set()
                for cell in re.findall(r"^\| ((?:`-[^`]+`(?:, )?)+) \|", sections[command], re.M):
                    documented.update(re.findall(r"`(-[^`]+)`", cell))
                self.assertEqual(documented, self.help_options(h.stdout))


class Hardening(Case):
    """What a hostile file, a careless path or a signal does (issue #12): one line and a non-zero
    exit, never an abort, never a destroyed file, bounded memory."""

    def test_channel_names_that_would_abort_openexr_are_refused(self):
        out = self.path("o.exr")
        for name, bad in {"nul": "\u0000", "newline": "a\nb", "empty": ""}.items():
            m = rewrite_model(self.model(), self.path(name + ".lrp"),
                              lambda h: h["channels"][0].__setitem__("name", bad))
            with self.subTest(name=name):
                r = run("render", m, "-o", out, "--size", "16x16")
                self.assertEqual(r.returncode, 1, r.stderr)  # not 134 (std::terminate)
                self.assertFails(r, name + ".lrp", "channel 0: name", output=out)
                self.assertFails(run("info", m), "channel 0: name")

    def test_aov_names_may_not_repeat_a_channel(self):
        m = rewrite_model(self.model(), self.path("h.lrp"), lambda h: h["channels"][0].__setitem__("name", "height"))
        out = self.path("o.exr")
        self.assertFails(run("render", m, "-o", out, "--size", "16x16", "--aov", "height"), "height", output=out)

    def test_special_files_are_never_replaced(self):
        model = self.model()
        fifo = self.path("fifo.exr")
        os.mkfifo(fifo)
        self.assertFails(run("render", model, "-o", fifo, "--size", "16x16"), "fifo.exr", "not a regular file")
        self.assertTrue(stat.S_ISFIFO(os.lstat(fifo).st_mode))
        os.remove(fifo)
        if os.geteuid() == 0:  # a device node needs root (CI runs as root)
            dev = self.path("null.lrp")
            os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
            self.assertFails(run("analyze", os.path.join(DATA, "brick.png"), "-o", dev), "null.lrp",
                             "not a regular file")
            self.assertTrue(stat.S_ISCHR(os.lstat(dev).st_mode))
            os.remove(dev)

    def test_symlinks_are_written_through(self):
        model = self.model()
        os.mkdir(self.path("real"))
        link = self.path("link.exr")
        os.symlink("real/t.exr", link)
        r = run("render", model, "-o", link, "--size", "16x16")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.islink(link))
        self.assertEqual(read_pixels(self.path("real/t.exr"))[0].shape, (16, 16, 1))

    def test_an_input_is_never_the_output(self):
        png = self.path("ex.png")
        with open(os.path.join(DATA, "brick.png"), "rb") as f:
            original = f.read()
        with open(png, "wb") as f:
            f.write(original)
        os.link(png, self.path("hard.png"))
        os.symlink("ex.png", self.path("soft.png"))
        for out in ("ex.png", "hard.png", "soft.png"):
            with self.subTest(out=out):
                self.assertFails(run("analyze", png, "-o", self.path(out)), out, "is the input")
        with open(png, "rb") as f:
            self.assertEqual(f.read(), original)
        # A model named .exr, rendered onto itself.
        model = self.path("m.exr")
        with open(self.model(), "rb") as f, open(model, "wb") as g:
            g.write(f.read())
        size = os.path.getsize(model)
        self.assertFails(run("render", model, "-o", model, "--size", "8x8"), "is the input")
        self.assertEqual(os.path.getsize(model), size)
        self.assertFails(run("render", self.model(), "-o", self.path("o.exr"), "--size", "8x8", "--preview",
                             self.model()), "is the input")

    def test_output_folder_messages_name_the_path_given(self):
        model = self.model()
        self.assertFails(run("render", model, "-o", self.dir + "/", "--size", "8x8"), self.dir + "/", "folder")
        self.assertFails(run("render", model, "-o", self.dir, "--size", "8x8"), "is a folder")
        missing = os.path.join(self.dir, "no-such-dir", "o.exr")
        r = run("render", model, "-o", missing, "--size", "8x8")
        self.assertFails(r, missing, "does not exist")
        self.assertNotIn(".tmp", r.stderr)

    def test_decompression_bomb_is_refused_from_its_header(self):
        bomb = self.path("bomb.png")
        grey_png_bomb(bomb, 30000)
        self.assertLess(os.path.getsize(bomb), 2 << 20)
        out = self.path("b.lrp")

        def limit():  # 1 GiB of address space: reading the pixels would need 3.4
            resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))

        r = subprocess.run([LRPNOISE, "analyze", bomb, "-o", out], capture_output=True, text=True, timeout=60,
                           stdin=subprocess.DEVNULL, preexec_fn=limit)
        self.assertFails(r, "bomb.png", "30000x30000", "--max-pixels", output=out)
        # A header that claims 100000^2 with a few rows of data: refused before any read.
        liar = self.path("liar.png")
        grey_png_bomb(liar, 100000, rows=4)
        r = subprocess.run([LRPNOISE, "analyze", liar, "-o", out], capture_output=True, text=True, timeout=60,
                           stdin=subprocess.DEVNULL, preexec_fn=limit)
        self.assertFails(r, "100000x100000", output=out)
        # Raised above it, the allocation fails cleanly under the limit: one line, no abort.
        r = subprocess.run([LRPNOISE, "analyze", liar, "-o", out, "--max-pixels", str(100000 * 100000),
                            "--max-memory", str(1 << 30)],
                           capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL, preexec_fn=limit)
        self.assertFails(r, "liar.png", "not enough memory", output=out)
        # With a real size and a lying body, a read error on one line (libpng's own lines captured).
        small_liar = self.path("small_liar.png")
        grey_png_bomb(small_liar, 256, rows=4)
        self.assertFails(run("analyze", small_liar, "-o", out), "small_liar.png", "cannot read image", output=out)

    def test_analysis_memory_is_estimated_before_reading(self):
        # 16384^2 (admitted by --max-pixels) used to run out of any address space: about 600
        # bytes a pixel. Now its estimate (28.5 GB) is over --max-memory (8192 MB): refused from
        # the header, under 1 GiB of address space, with what would fit.
        bomb = self.path("bomb16k.png")
        grey_png_bomb(bomb, 16384)
        out = self.path("b.lrp")

        def limit():
            resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))

        start = time.time()
        r = subprocess.run([LRPNOISE, "analyze", bomb, "-o", out], capture_output=True, text=True, timeout=60,
                           stdin=subprocess.DEVNULL, preexec_fn=limit)
        self.assertFails(r, "bomb16k.png", "16384x16384", "needs about 28.5 GB", "--max-memory 8192 MB",
                         "--structure 0 needs 15.2 GB", output=out)
        self.assertLess(time.time() - start, 5)
        # The budget is the option's: 1024^2 at auto needs about 0.7 GB, over 300 MB.
        grey_png_bomb(bomb, 1024)
        r = run("analyze", bomb, "-o", out, "--max-memory", 300)
        self.assertFails(r, "1024x1024", "needs about 0.7 GB", "--max-memory 300 MB", output=out)

    def test_truncated_png_is_one_line(self):
        with open(os.path.join(DATA, "brick.png"), "rb") as f:
            data = f.read()
        png = self.path("cut.png")
        with open(png, "wb") as f:
            f.write(data[:len(data) // 3])
        r = run("analyze", png, "-o", self.path("c.lrp"))
        self.assertFails(r, "cut.png", "cannot read image")  # one line: libpng's own are captured

    def test_wide_render_memory_does_not_grow_with_the_width(self):
        model = self.model()
        peaks = {}
        for w in (4096, 1048576):
            out = self.path("w%d.exr" % w)
            proc = subprocess.Popen([LRPNOISE, "render", model, "-o", out, "--size", "%dx64" % w],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
            _, status, usage = os.wait4(proc.pid, 0)
            err = proc.stderr.read().decode()
            proc.stderr.close()
            proc.returncode = os.waitstatus_to_exitcode(status)
            self.assertEqual(proc.returncode, 0, err)
            peaks[w] = usage.ru_maxrss / 1024.0  # MiB
            os.remove(out)
        print("peak RSS (MiB) by width:", peaks, file=sys.stderr)
        # Blocks are 8192 columns: a render across a block's edge is the region render of the same
        # pixels, bit for bit.
        wide, part = self.path("wide.exr"), self.path("part.exr")
        self.assertEqual(run("render", model, "-o", wide, "--size", "8320x64").returncode, 0)
        self.assertEqual(run("render", model, "-o", part, "--size", "256x64", "--origin", "8064,0").returncode, 0)
        np.testing.assert_array_equal(read_pixels(wide)[0][:, 8064:8320], read_pixels(part)[0])
        # docs/engine.md, "Memory": a render's own memory is bounded whatever the width.
        self.assertLess(peaks[1048576], 256, peaks)
        self.assertLess(peaks[1048576], peaks[4096] + 64, peaks)

    def render_and_signal(self, signals, gap=0.0):
        out = self.path("big.exr")
        proc = subprocess.Popen([LRPNOISE, "render", self.model(), "-o", out, "--size", "8192x8192",
                                 "--preview", self.path("big.png")],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wait_for_render(proc, self.dir)
        for sig in signals:
            proc.send_signal(sig)
            time.sleep(gap)
        _, err = proc.communicate(timeout=120)
        return proc, out, err

    def test_hup_quit_and_a_second_int_leave_nothing(self):
        for signals in ([signal.SIGHUP], [signal.SIGQUIT], [signal.SIGINT, signal.SIGINT]):
            with self.subTest(signals=signals):
                proc, out, _ = self.render_and_signal(signals, gap=0.01)
                self.assertNotEqual(proc.returncode, 0)
                self.assertFalse(os.path.exists(out))
                self.assertEqual([f for f in os.listdir(self.dir) if ".tmp" in f], [])

    def test_sigkill_leftovers_go_with_the_next_run(self):
        proc, out, _ = self.render_and_signal([signal.SIGKILL])
        self.assertEqual(proc.returncode, -signal.SIGKILL)
        left = [f for f in os.listdir(self.dir) if ".tmp" in f]
        self.assertEqual(len(left), 2, left)  # the EXR's and the preview's: SIGKILL cannot be caught
        self.assertFalse(os.path.exists(out))
        r = run("render", self.model(), "-o", out, "--size", "64x64", "--preview", self.path("big.png"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual([f for f in os.listdir(self.dir) if ".tmp" in f], [])
        self.assertEqual(read_pixels(out)[0].shape, (64, 64, 1))

    def test_numbers_are_decimal_and_finite(self):
        model = self.model()
        out = self.path("o.exr")
        for args, word in ((["--seed", "0x10"], "0x10"), (["--seed", " 5"], "--seed"), (["--scale", "nan"], "nan"),
                           (["--threads", "1e1"], "1e1")):
            with self.subTest(args=args):
                r = run("render", model, "-o", out, "--size", "8x8", *args)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertFails(r, word, output=out)
        r = run("bench", model, "--seconds", "nan", "--size", "8x8")
        self.assertFails(r, "nan")
        r = run("analyze", os.path.join(DATA, "brick.png"), "-o", self.path("s.lrp"), "--seed", "0x10")
        self.assertFails(r, "0x10")


if __name__ == "__main__":
    LRPNOISE, DATA = command_case.configure(sys.argv)
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
