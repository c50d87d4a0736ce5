# SPDX-License-Identifier: BSD-3-Clause
"""python.api_test: lrpnoise.analyze, Model.read/write/info/channels/palette, and every argument's
bad values, against the `lrpnoise` command (the same models, the same messages).

Run as: python3 -P python/api_test.py (PYTHONPATH, LRPNOISE, LRP_DATA: see tests/support/python_support.py)
"""
import os
import subprocess
import sys
import warnings

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
from python_support import (COLOUR, COLOUR_OPTIONS, GREY, GREY_OPTIONS, Case, bits, example, main, run,  # noqa: E402
                            write_image)

import lrpnoise  # noqa: E402

def read_uint8(path):
    inp = oiio.ImageInput.open(path)
    px = inp.read_image(0, 0, 0, inp.spec().nchannels, oiio.UINT8)
    inp.close()
    return px


def info_text(info):
    """`lrpnoise info`'s text made from Model.info() alone, with the command's formats: equal to
    the command's output only if the dict holds every figure it prints."""
    out = ["%s: lrpnoise model, format version %d, %.1f KB" % (info["file"], info["format_version"], info["kb"]),
           "  input          %s, %d x %d px" % (info["source"] or "-", info["input_width"], info["input_height"]),
           "  cosines J      %d asked, strata L %d asked" % (info["cosines"], info["strata_asked"]),
           "  Welch blocks   %d x %d (bins 1/%d cycle/px)" % ((info["welch_block"],) * 3),
           "  table          %d frequencies per sub-stratum, delta scale %g" % (info["table_size"], info["delta_scale"]),
           "  default seed   %d" % info["seed"]]
    if info["choice"]:
        out.append("  chosen         %s" % info["choice"])
    g = info["shift"]
    if g:
        stagger = (" + a random multiple of %.2f px" % g["quantum"]) if g["quantum"] > 0 else " + a random share of the cell"
        lattice = ", ".join("(%.2f, %.2f)" % tuple(v) for v in g["lattice"]) or "none"
        out.append("  shift cells    %.1f x %.1f px from (%.2f, %.2f), rows staggered by %.2f px a row%s, fades %.3g x %.3g "
                   "of a cell for copies correlated %.2f x %.2f; lattice %s"
                   % (*g["cell"], *g["origin"], g["shear"], stagger, *g["fade"], *g["correlation"], lattice))
    p = info["palette"]
    if p:
        out.append("  palette        %d colours (scene-linear RGB, by luminance)" % len(p["colours"]))
        out.append("    %-3s %-26s %-26s %7s %15s %9s" % ("k", "D_k", "V_k", "share", "v range", "I(k)"))
        for c in p["colours"]:
            out.append("    %-3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.1f%% %7.2f %7.2f %9.3f" % (
                c["k"], *c["colour"], *c["variation"], 100.0 * c["share"], c["v_min"], c["v_max"], c["index_value"]))
        out.append("    index thresholds: %s" % (", ".join("%f" % t for t in p["thresholds"]) or "-"))
        out.append("    coordinate: clamped to [v_min, v_max] (no value tables)" if p["coordinate_knots"] is None else
                   "    coordinate: one value table per colour (eq. M22), %d knots each" % p["coordinate_knots"])
    for ch in info["channels"]:
        out.append("  channel %s: mean %.6g, variance %.6g (std %.6g), %d strata, %d cosines" % (
            ch["name"], ch["mean"], ch["variance"], ch["std"], len(ch["strata"]), ch["cosines"]))
        h = ch["histogram"]
        if h:
            out.append("    values: Gaussianised; value table of %d knots on z in [%.3f, %.3f] back to [%.6g, %.6g] "
                       "(eq. M22)" % (h["knots"], h["z_lo"], h["z_hi"], h["y_lo"], h["y_hi"]))
        st = ch["structure"]
        if st:
            out.append("    structure: r = %.1f%%, |R| = %.3f%% of the spectrum, energy %.6g (%.1f%%)" % (
                100.0 * st["proportion"], 100.0 * st["region_fraction"], st["energy"], st["share_percent"]))
            out.append("    structure raster: %d x %d samples (every %.3g px), 8-bit codes of %d levels, relative RMS error "
                       "%.4f" % (st["samples_x"], st["samples_y"], st["sample_spacing"], st["levels"],
                                 st["relative_error"]))
        else:
            out.append("    structure: none (r = 0)")
        out.append("    %-8s %10s %6s %10s %10s %12s %8s" % ("stratum", "Delta(px)", "J_S", "bins", "eff.bins",
                                                            "energy", "share"))
        for i, s in enumerate(ch["strata"]):
            out.append("    %-8d %10.3f %6d %10d %10.1f %12.6g %7.1f%%" % (
                i, s["delta"], s["count"], s["bins"], s["effective_bins"], s["energy"], s["share_percent"]))
    if info["turbulence"]:
        out.append("  turbulence n_T: %d strata, %d cosines, unit variance" % (
            info["turbulence"]["strata"], info["turbulence"]["cosines"]))
    return "\n".join(out) + "\n"


class Analyze(Case):
    def test_a_path_analyses_into_the_commands_model(self):
        for image, kwargs, options in (
                (GREY, {}, ()),
                (COLOUR, dict(cosines=30, colors=4, seed=7, structure=0.5, max_kb=32), COLOUR_OPTIONS),
                (GREY, dict(strata=3, structure=0, histogram=False, grey=True), GREY_OPTIONS)):
            with self.subTest(image=image, kwargs=kwargs):
                cli = lrpnoise.Model.read(self.cli_model(image, *options))
                model = lrpnoise.analyze(example(image), **kwargs)
                self.assertEqual(model.identity, cli.identity)  # the same encoding, source name included
                ours, theirs = model.info(), cli.info()
                self.assertIsNone(ours.pop("file"))
                theirs.pop("file")
                self.assertEqual(ours, theirs)  # kb too: the encoding's size is the file's
        # os.PathLike and bytes paths, as Python's own file functions take them.
        import pathlib
        model = lrpnoise.analyze(example(GREY))
        self.assertEqual(lrpnoise.analyze(pathlib.Path(example(GREY))).identity, model.identity)
        self.assertEqual(lrpnoise.analyze(os.fsencode(example(GREY))).identity, model.identity)
        # A bytes path that is not UTF-8 names its file (it used to raise RuntimeError), a missing
        # one is an OSError, and a NUL is refused as open() refuses it (it used to cut the path
        # short and analyse another file).
        import shutil
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            odd = os.path.join(os.fsencode(d), b"\xff\xfe.png")
            shutil.copyfile(example(GREY), odd)
            ours, theirs = lrpnoise.analyze(odd).info(), model.info()
            for i in (ours, theirs):
                i.pop("file"), i.pop("source"), i.pop("kb")
            self.assertEqual(ours, theirs)
            self.assertEqual(lrpnoise.analyze(os.fsdecode(odd)).identity, lrpnoise.analyze(odd).identity)
            with self.assertRaises(OSError):
                lrpnoise.analyze(b"\xff\xfe/nope")
            for bad in (example(GREY) + "\0.png", os.fsencode(example(GREY)) + b"\0x"):
                with self.assertRaisesRegex(ValueError, "null byte"):
                    lrpnoise.analyze(bad)
            with self.assertRaisesRegex(ValueError, "null byte"):
                model.write(os.path.join(d, "m.lrp\0x"))
            self.assertEqual(os.listdir(d), [b"\xff\xfe.png".decode("utf-8", "surrogateescape")])

    def test_arrays_analyse_as_their_files(self):
        def same(a, b):
            ia, ib = a.info(), b.info()
            for i in (ia, ib):
                i.pop("file"), i.pop("source"), i.pop("kb")  # the file's name is in the encoding
            self.assertEqual(ia, ib)
            self.assertTrue(np.array_equal(bits(a.render(40, 32, origin=(7, 9))), bits(b.render(40, 32, origin=(7, 9)))))

        # uint8 is sRGB, as an 8-bit file is: the same model as the PNG's (but its file name).
        rgb = read_uint8(example(COLOUR))
        self.assertEqual(rgb.dtype, np.uint8)
        from_file = lrpnoise.analyze(example(COLOUR), cosines=30)
        same(lrpnoise.analyze(rgb, cosines=30), from_file)
        # Strided views, an alpha channel and the file's in_colorspace read the same pixels.
        flipped = np.ascontiguousarray(rgb[::-1, ::-1])
        same(lrpnoise.analyze(flipped[::-1, ::-1], cosines=30), from_file)
        rgba = np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=2)
        same(lrpnoise.analyze(rgba, cosines=30), from_file)
        same(lrpnoise.analyze(rgb, cosines=30, in_colorspace="sRGB"), from_file)
        # Float is scene-linear, as a float EXR is; float64, H x W and H x W x 1 alike.
        linear = np.random.default_rng(3).gamma(2.0, 0.1, (64, 80)).astype(np.float32)
        exr = self.path("linear.exr")
        write_image(exr, linear)
        # (OIIO reads any EXR back as "Linear", which goes through an OCIO processor to the config's
        # "linear" and moves a few values by an ulp: name the config's own to compare bits.)
        from_exr = lrpnoise.analyze(exr, in_colorspace="linear")
        for array in (linear, linear[:, :, None], linear.astype(np.float64), linear.astype(np.float16)):
            if array.dtype == np.float16:
                self.assertNotEqual(lrpnoise.analyze(array).identity, from_exr.identity)  # rounded pixels
                continue
            same(lrpnoise.analyze(array), from_exr)
        # uint8 and float give other models: the transfer function is applied to one only.
        self.assertNotEqual(lrpnoise.analyze(rgb.astype(np.float32) / 255).identity,
                            lrpnoise.analyze(rgb).identity)

    def test_reduced_k_is_a_warning(self):
        img = np.zeros((32, 32, 3), np.uint8)
        img[:, :16] = [200, 50, 25]
        img[:, 16:] = [25, 75, 180]
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            model = lrpnoise.analyze(img, colors=5)
        self.assertEqual([str(w.message) for w in seen],
                         ["lrpnoise: note: only 2 distinct colours: K reduced from 5 to 2"])
        self.assertEqual(model.palette.shape, (2, 3))


class ModelFiles(Case):
    def test_write_read_round_trip_bit_for_bit(self):
        for image in (GREY, COLOUR):
            with self.subTest(image=image):
                model = lrpnoise.analyze(example(image), cosines=40)
                a, b = self.path("a.lrp"), self.path("b.lrp")
                model.write(a)
                again = lrpnoise.Model.read(a)
                again.write(b)
                with open(a, "rb") as fa, open(b, "rb") as fb:
                    self.assertEqual(fa.read(), fb.read())
                self.assertEqual(again.identity, model.identity)
                ours, theirs = model.info(), again.info()
                self.assertEqual(theirs.pop("file"), a)
                ours.pop("file")
                self.assertEqual(ours, theirs)
                self.assertTrue(np.array_equal(bits(model.render(33, 21, seed=5)), bits(again.render(33, 21, seed=5))))
                # The command reads what Python wrote: the same figures (next test) and pixels.
                self.assertEqual(run("info", a).returncode, 0)

    def test_info_holds_every_figure_the_command_prints(self):
        for image, options in ((GREY, ()), (COLOUR, COLOUR_OPTIONS), (GREY, GREY_OPTIONS)):
            with self.subTest(image=image, options=options):
                path = self.cli_model(image, *options)
                printed = run("info", path)
                self.assertEqual(printed.returncode, 0, printed.stderr)
                self.assertEqual(info_text(lrpnoise.Model.read(path).info()), printed.stdout)

    def test_channels_and_palette(self):
        grey = lrpnoise.analyze(example(GREY))
        self.assertEqual(grey.channels, ("Y",))
        self.assertEqual(grey.palette.shape, (0, 3))
        self.assertEqual(grey.channel_names(("normal", "height")), ["Y", "height", "N.X", "N.Y", "N.Z"])
        colour = lrpnoise.analyze(example(COLOUR), colors=4)
        self.assertEqual(colour.channels, ("R", "G", "B"))
        self.assertEqual(colour.palette.dtype, np.float32)
        self.assertEqual(colour.palette.tolist(), [c["colour"] for c in colour.info()["palette"]["colours"]])
        self.assertEqual(colour.channel_names("gradient"), ["R", "G", "B", "gradient.X", "gradient.Y"])
        self.assertEqual(colour.render(8, 4, aov=("height", "gradient", "normal")).shape, (4, 8, 9))
        self.assertEqual(grey.seed, 0)
        self.assertEqual(lrpnoise.analyze(example(GREY), seed=4294967295).seed, 4294967295)
        self.assertIn("fabric_quilted_grey_96.png 96x96, grey (Y)", repr(grey))
        with self.assertRaises(TypeError):
            lrpnoise.Model()


class Errors(Case):
    def test_analyze_bad_options(self):
        grey = example(GREY)
        for kwargs, message in (
                (dict(cosines=0), "cosines (J) must be in 1..1024"), (dict(cosines=-3), "cosines (J) must be in 1..1024"),
                (dict(cosines=100000), "cosines (J) must be in 1..1024"),
                (dict(cosines=2 ** 70), "cosines (J) must be in 1..1024"),
                (dict(strata=0), "strata (L) must be in 1..16"), (dict(strata=99), "strata (L) must be in 1..16"),
                (dict(structure=-0.1), "structure proportion r must be in [0, 1]"),
                (dict(structure=1.5), "structure proportion r must be in [0, 1]"),
                (dict(structure=float("nan")), "structure proportion r must be in [0, 1]"),
                (dict(structure="half"), 'structure must be "auto" or a number in [0, 1]'),
                (dict(structure="0.3"), 'structure must be "auto" or a number in [0, 1]'),
                (dict(histogram="off"), 'histogram must be "auto", True or False'),
                (dict(colors=0), "colours (K) must be in 1..16"), (dict(colors=17), "colours (K) must be in 1..16"),
                (dict(max_kb=0), "size budget (max KB) must be in (0, 1e6]"),
                (dict(max_kb=-5), "size budget (max KB) must be in (0, 1e6]"),
                (dict(max_kb=float("nan")), "size budget (max KB) must be in (0, 1e6]"),
                (dict(max_kb=1e7), "size budget (max KB) must be in (0, 1e6]"),
                (dict(max_kb=10 ** 400), "size budget (max KB) must be in (0, 1e6]"),
                (dict(seed=-1), "--seed must be in 0..4294967295"), (dict(seed=2 ** 32), "--seed must be in 0..4294967295")):
            with self.subTest(kwargs=kwargs):
                self.assertRaisesMessage(ValueError, message, lrpnoise.analyze, grey, **kwargs)
        # The command's own message for a colourspace not in the config.
        self.assertRaisesMessage(ValueError, self.cli_error("analyze", grey, "-o", self.path("o.lrp"), "--in-colorspace",
                                                            "NoSuchSpace"),
                                 lrpnoise.analyze, grey, in_colorspace="NoSuchSpace")
        for kwargs in (dict(cosines="50"), dict(cosines=5.0), dict(cosines=True), dict(structure=None),
                       dict(histogram=1), dict(histogram=None), dict(grey=1), dict(in_colorspace=3), dict(seed=None)):
            with self.subTest(kwargs=kwargs):
                self.assertRaises(TypeError, lrpnoise.analyze, grey, **kwargs)
        self.assertRaises(TypeError, lrpnoise.analyze, grey, 50)  # options are keywords
        self.assertRaises(TypeError, lrpnoise.analyze, None)

    def test_analyze_bad_files_have_the_commands_messages(self):
        text = self.path("notes.png")
        with open(text, "w") as f:
            f.write("this is not an image\n" * 20)
        for path in (self.path("nope.png"), self.dir, text):
            with self.subTest(path=path):
                self.assertRaisesMessage(OSError, self.cli_error("analyze", path, "-o", self.path("o.lrp")),
                                         lrpnoise.analyze, path)
        small = self.path("small.exr")
        write_image(small, np.random.default_rng(1).random((12, 40)))
        self.assertRaisesMessage(ValueError, self.cli_error("analyze", small, "-o", self.path("o.lrp")),
                                 lrpnoise.analyze, small)

    def test_analyze_bad_arrays(self):
        rng = np.random.default_rng(2)
        good = rng.random((64, 64)).astype(np.float32)
        nan = good.copy()
        nan[5, 9] = np.nan
        inf = good.copy()
        inf[5, 9] = -np.inf
        for array, message in (
                (rng.random((12, 40)).astype(np.float32), "image is 40x12, smaller than the minimum 16x16"),
                (np.full((64, 64), 0.5, np.float32), "constant"),
                (nan, "pixel (9, 5) is NaN or infinite"), (inf, "pixel (9, 5) is NaN or infinite"),
                (np.zeros((0, 64), np.float32), "image has a side of 0 pixels"),
                (np.zeros((64, 64, 0), np.float32), "image has no channels"),
                (good.astype(np.int64), "image of dtype int64: uint8 or uint16 (sRGB) or float16, float32, float64 "
                                        "(scene-linear) expected"),
                (good > 0.5, "image of dtype bool"), (good.astype(np.complex64), "image of dtype complex64"),
                (np.array(["a", "b"]), "image must be H x W or H x W x C, not 1-dimensional"),
                (good[None, :, :, None], "image must be H x W or H x W x C, not 4-dimensional"),
                (np.broadcast_to(np.float32(0.5), (2 ** 31 + 5, 16)), "more than"),
                ([[0.5]], "smaller than the minimum")):
            with self.subTest(message=message):
                with self.assertRaises(ValueError) as caught:
                    lrpnoise.analyze(array)
                self.assertIn(message, str(caught.exception))
        self.assertRaisesMessage(ValueError, "--in-colorspace \"NoSuchSpace\" is not in the OCIO config " +
                                 lrpnoise.ocio_config(), lrpnoise.analyze, good, in_colorspace="NoSuchSpace")

    def test_bad_model_files_have_the_commands_messages(self):
        good_path = self.cli_model(GREY)
        with open(good_path, "rb") as f:
            good = f.read()
        variants = {"trunc.lrp": good[:len(good) // 2], "corrupt.lrp": good[:200] + bytes([good[200] ^ 1]) + good[201:]}
        for name, data in variants.items():
            p = self.path(name)
            with open(p, "wb") as f:
                f.write(data)
            with self.subTest(model=name):
                self.assertRaisesMessage(ValueError, self.cli_error("info", p), lrpnoise.Model.read, p)
        for p in (self.path("none.lrp"), self.dir):
            with self.subTest(model=p):
                self.assertRaisesMessage(OSError, self.cli_error("info", p), lrpnoise.Model.read, p)
        self.assertRaises(TypeError, lrpnoise.Model.read, 5)

    def test_write_errors(self):
        model = lrpnoise.Model.read(self.cli_model(GREY))
        for path, words in ((os.path.join(self.dir, "missing", "m.lrp"), "does not exist"),
                           (self.dir, "is a folder; give a file name")):
            with self.subTest(path=path):
                with self.assertRaises(OSError) as caught:
                    model.write(path)
                self.assertIn(words, str(caught.exception))
        self.assertFalse([f for f in os.listdir(self.dir) if ".tmp" in f], "temporary files left behind")

    def test_render_bad_arguments_have_the_commands_messages(self):
        path = self.cli_model(GREY)
        model = lrpnoise.Model.read(path)
        out = self.path("o.exr")
        # One case per message, against the command (each run of it takes 0.4 s to start).
        for kwargs, args in (
                (dict(width=0, height=10), ("--size", "0x10")),
                (dict(width=-5, height=10), ("--size", "-5x10")),
                (dict(origin=(1, float("inf"))), ("--origin", "1.0,inf")),
                (dict(layer="bad\nname"), ("--layer", "bad\nname")),
                (dict(turbulence=2e6), ("--turbulence", "2e6")),
                (dict(aov=("height", "depth")), ("--aov", "height,depth")),
                (dict(aov="normal", bump_scale=0), ("--aov", "normal", "--bump-scale", "0"))):
            with self.subTest(kwargs=kwargs):
                size = (kwargs.pop("width", 8), kwargs.pop("height", 8))
                args = ("--size", "%dx%d" % size) + args if "--size" not in args else args
                self.assertRaisesMessage(ValueError, self.cli_error("render", path, "-o", out, *args),
                                         model.render, *size, **kwargs)
        # The same messages for other values (and where the command's parser answers first, in its
        # own words, the same check).
        for kwargs, message in (
                (dict(width=10 ** 20), "--size \"100000000000000000000x8\" is not WxH"),
                (dict(width=2000000, height=16), "--size 2000000x16 is too large (each side at most 1048576)"),
                (dict(scale=-2), "--scale must be a finite number > 0"),
                (dict(origin=(2e9, 0)), "--origin/--scale reach texture coordinates beyond 1e9"),
                (dict(filter="gauss"), "--filter \"gauss\" is not box or none"),
                (dict(scale=0), "--scale must be a finite number > 0"),
                (dict(scale=float("nan")), "--scale must be a finite number > 0"),
                (dict(scale=10 ** 400), "--scale must be a finite number > 0"),
                (dict(origin=(1,)), "--origin \"1.0\" is not X,Y (two finite numbers)"),
                (dict(origin=(1, 2, 3)), "--origin \"1.0,2.0,3.0\" is not X,Y (two finite numbers)"),
                (dict(layer=""), "--layer \"\" is not one of noise, structure, structure+shift, all"),
                (dict(turbulence=-1), "--turbulence must be a finite number in 0..1e6"),
                (dict(turbulence=float("nan")), "--turbulence must be a finite number in 0..1e6"),
                (dict(aov="height,gradient"), "--aov \"height,gradient\" is not one of height, gradient, normal"),
                (dict(aov="normal", bump_scale=float("inf")), "--bump-scale must be a finite number in (0, 1e6]"),
                (dict(seed=-2), "--seed must be in 0..4294967295 (or -1: the model's)"),
                (dict(seed=2 ** 32), "--seed must be in 0..4294967295 (or -1: the model's)"),
                (dict(threads=-1), "--threads must be in 0..1024 (0: all cores)"),
                (dict(threads=2 ** 40), "--threads must be in 0..1024 (0: all cores)")):
            with self.subTest(kwargs=kwargs):
                size = (kwargs.pop("width", 8), kwargs.pop("height", 8))
                self.assertRaisesMessage(ValueError, message, model.render, *size, **kwargs)
        for args, kwargs in (((8.0, 8), {}), (("8", 8), {}), ((8, 8), dict(origin="0,0")), ((8, 8), dict(origin=0)),
                             ((8, 8), dict(origin=("a", 0))), ((8, 8), dict(scale="1")), ((8, 8), dict(layer=None)),
                             ((8, 8), dict(filter=1)), ((8, 8), dict(aov=(1,))), ((8, 8), dict(seed=1.5)),
                             ((8, 8), dict(threads=True)), ((8, 8, (0, 0)), {})):
            with self.subTest(args=args, kwargs=kwargs):
                self.assertRaises(TypeError, model.render, *args, **kwargs)
        self.assertFalse(os.path.exists(out))

    def test_sample_bad_arguments(self):
        model = lrpnoise.analyze(example(GREY))
        pts = np.zeros((4, 2))
        for args, kwargs, message in (
                ((np.zeros((4, 3)),), {}, "points must be an N x 2 array of texture positions (x, y)"),
                ((np.zeros(2),), {}, "points must be an N x 2 array of texture positions (x, y)"),
                ((np.zeros((2, 2, 2)),), {}, "points must be an N x 2 array of texture positions (x, y)"),
                ((np.array([["a", "b"]]),), {}, "points must be an N x 2 array of texture positions (x, y)"),
                ((None,), {}, "points must be an N x 2 array of texture positions (x, y)"),
                (([[0, 0], [np.nan, 1]],), {}, "points[1] is not finite"),
                (([[0, 0], [0, np.inf]],), {}, "points[1] is not finite"),
                (([[2e9, 0]],), {}, "points[0] is beyond 1e9 texture units"),
                ((pts, np.zeros((3, 2))), {}, "footprints must be None, a pair (x, y) or an N x 2 array, N the points'"),
                ((pts, 1.0), {}, "footprints must be None, a pair (x, y) or an N x 2 array, N the points'"),
                ((pts, (-1, 0)), {}, "footprints[0] is not two finite widths in 0..1e9"),
                ((pts, (np.nan, 0)), {}, "footprints[0] is not two finite widths in 0..1e9"),
                ((pts, (1e10, 0)), {}, "footprints[0] is not two finite widths in 0..1e9"),
                ((pts,), dict(layer="bricks"), "--layer \"bricks\" is not one of noise, structure, structure+shift, all"),
                ((pts,), dict(turbulence=-1), "--turbulence must be a finite number in 0..1e6"),
                ((pts,), dict(seed=2 ** 32), "--seed must be in 0..4294967295 (or -1: the model's)"),
                ((pts,), dict(threads=-1), "--threads must be in 0..1024 (0: all cores)")):
            with self.subTest(message=message, kwargs=kwargs):
                self.assertRaisesMessage(ValueError, message, model.sample, *args, **kwargs)
        for args, kwargs in (((pts, None, 1), {}), ((pts,), dict(layer=3)), ((pts,), dict(seed="1"))):
            with self.subTest(args=args, kwargs=kwargs):
                self.assertRaises(TypeError, model.sample, *args, **kwargs)
        self.assertEqual(model.sample(np.zeros((0, 2))).shape, (0, 1))


class Example(Case):
    def test_the_documented_batch_example_runs(self):
        # python/examples/contact_sheet.py (docs/python.md) on three of the bundled examples.
        folder = self.path("textures")
        os.mkdir(folder)
        for name in (GREY, COLOUR, "sponge_64.png"):
            os.symlink(example(name), os.path.join(folder, name))
        script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "examples", "contact_sheet.py")
        sheet = self.path("sheet.png")
        r = subprocess.run([sys.executable, "-P", script, folder, self.path("models"), sheet, "--cell", "64",
                            "--columns", "2", "--cosines", "20"], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(os.listdir(self.path("models"))),
                         ["fabric_quilted_grey_96.lrp", "rust_peeling_96.lrp", "sponge_64.lrp"])
        self.assertEqual(lrpnoise.Model.read(self.path("models/sponge_64.lrp")).info()["cosines"], 20)
        inp = oiio.ImageInput.open(sheet)
        spec = inp.spec()
        inp.close()
        # 2 pairs of 64 px panels (8 px apart) to a row, 16 px between pairs, 8 px margins; 2 rows
        # of an 18 px label band, the panels and 8 px.
        self.assertEqual((spec.width, spec.height, spec.nchannels), (8 + 2 * 136 + 16 + 8, 8 + 2 * 90, 3))


if __name__ == "__main__":
    main()
