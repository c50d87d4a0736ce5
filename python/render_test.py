# SPDX-License-Identifier: BSD-3-Clause
"""python.render_test: Model.render against `lrpnoise render`'s EXR (bit for bit), and Model.sample
(the point evaluator) against render at pixel centres.

Run as: python3 -P python/render_test.py (PYTHONPATH, LRPNOISE, LRP_DATA: see tests/support/python_support.py)
"""
import os
import signal
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
from python_support import COLOUR, COLOUR_OPTIONS, GREY, Case, bits, example, main, read_exr, run  # noqa: E402

import lrpnoise  # noqa: E402

# The contract: the fast engine and the point evaluator are each within 1e-4 of the texture's
# standard deviation of the reference evaluator (values and gradients), so within 2e-4 of each
# other. Measured here (every ISA path gives the same bits, so these are the numbers on any
# machine), as the largest difference over a channel's standard deviation in the region: values
# and heights at most 5.7e-6 apart, gradients 6.6e-5 (a grey model's value table, eq. M22,
# steepens them). The tests hold values and heights to 3e-5 and gradients to 1.5e-4, about twice
# to five times what they show and below what the contract allows.
VALUE_TOLERANCE, GRADIENT_TOLERANCE = 3e-5, 1.5e-4


def pixel_centres(width, height, origin, scale):
    j, i = np.mgrid[0:height, 0:width]
    return np.stack([origin[0] + (i + 0.5) * scale, origin[1] + (j + 0.5) * scale], axis=-1).reshape(-1, 2)


def relative_error(a, b):
    """max |a - b| per channel over the channel's standard deviation (the render's), the largest;
    over 1 where a channel is flat (a layer the model does not have: the noise at r = 1)."""
    a, b = a.reshape(-1, a.shape[-1]), b.reshape(-1, b.shape[-1])
    std = b.std(axis=0)
    return float(np.max(np.abs(a - b).max(axis=0) / np.where(std > 0, std, 1.0)))


def interrupted_after(case, setup, call, image, delay, timeout=60):
    """Runs `setup`, then `call` (Python source; `sys.argv[1]` is the bundled example `image`) in
    a child Python, sends it SIGINT `delay` seconds into the call, and returns the seconds the
    call took to raise KeyboardInterrupt (failing `case` if it finished instead)."""
    script = ("import sys, time, numpy as np, lrpnoise\n" + setup + "\n"
              "print('ready', flush=True)\n"
              "t = time.perf_counter()\n"
              "try:\n"
              "    " + call + "\n"
              "    print('finished %.2f' % (time.perf_counter() - t))\n"
              "except KeyboardInterrupt:\n"
              "    print('interrupted %.2f' % (time.perf_counter() - t))\n")
    p = subprocess.Popen([sys.executable, "-P", "-c", script, example(image)], stdout=subprocess.PIPE, text=True)
    case.assertEqual(p.stdout.readline().strip(), "ready")
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=timeout)
    case.assertEqual(p.returncode, 0)
    case.assertTrue(out.startswith("interrupted "), out)
    return float(out.split()[1])


class Render(Case):
    def test_render_is_the_commands_exr_bit_for_bit(self):
        options = [
            (dict(), ()),
            (dict(origin=(1000.25, -37.5), scale=0.7, seed=7, layer="structure+shift", turbulence=2, filter="none",
                  aov=("height", "gradient", "normal"), bump_scale=2.5, threads=1),
             ("--origin", "1000.25,-37.5", "--scale", "0.7", "--seed", "7", "--layer", "structure+shift",
              "--turbulence", "2", "--filter", "none", "--aov", "height,gradient,normal", "--bump-scale", "2.5",
              "--threads", "1")),
            (dict(origin=(-300, 50), scale=2.5, layer="noise", aov="gradient"),
             ("--origin", "-300,50", "--scale", "2.5", "--layer", "noise", "--aov", "gradient"))]
        for image, analysis, cases in ((GREY, (), options), (COLOUR, COLOUR_OPTIONS, options[:2])):
            model_path = self.cli_model(image, *analysis)
            model = lrpnoise.Model.read(model_path)
            for kwargs, args in cases:
                with self.subTest(image=image, kwargs=kwargs):
                    out = self.path("o.exr")
                    r = run("render", model_path, "-o", out, "--size", "300x70", *args)
                    self.assertEqual(r.returncode, 0, r.stderr)
                    exr = read_exr(out)
                    ours = model.render(300, 70, **kwargs)
                    names = model.channel_names(kwargs.get("aov", ()))
                    self.assertEqual(sorted(names), sorted(exr))
                    self.assertEqual(ours.shape, (70, 300, len(names)))
                    self.assertEqual(ours.dtype, np.float32)
                    self.assertTrue(ours.flags.c_contiguous and ours.flags.owndata)
                    for c, name in enumerate(names):
                        self.assertTrue(np.array_equal(bits(ours[:, :, c]), bits(exr[name])), name)

    def test_bands_regions_and_threads_give_the_same_bits(self):
        # 8448 px wide: 33 engine tiles across, so the render goes in bands of 256 rows (and the
        # normal through compose()): the crop of two bands equals a region inside one.
        model = lrpnoise.analyze(example(GREY), cosines=20)
        full = model.render(8448, 300, aov="normal", filter="none", seed=3)
        region = model.render(40, 90, origin=(8000, 200), aov="normal", filter="none", seed=3, threads=1)
        self.assertTrue(np.array_equal(bits(full[200:290, 8000:8040]), bits(region)))
        self.assertTrue(np.array_equal(bits(model.render(64, 48, seed=3)), bits(full[:48, :64, :1])))
        # The region above reused the full render's prepared view (only the origin differed); a
        # model that never rendered prepares its own and gets the same bits.
        path = self.path("m.lrp")
        model.write(path)
        cold = lrpnoise.Model.read(path).render(40, 90, origin=(8000, 200), aov="normal", filter="none", seed=3)
        self.assertTrue(np.array_equal(bits(cold), bits(region)))
        # The seed matters; None is the model's.
        self.assertTrue(np.array_equal(bits(model.render(32, 32, seed=None)), bits(model.render(32, 32, seed=0))))
        self.assertGreater(float(np.abs(model.render(32, 32, seed=1) - model.render(32, 32)).mean()),
                           0.1 * full[:, :, 0].std())

    def test_ctrl_c_stops_a_long_render(self):
        # SIGINT half a second into an 8192^2 render (bands of 256 rows, about 8 s here): a
        # KeyboardInterrupt at the next band.
        seconds = interrupted_after(self, "m = lrpnoise.analyze(sys.argv[1])", "m.render(8192, 8192)", GREY, 0.5)
        self.assertLess(seconds, 3.0)


class Sample(Case):
    def test_ctrl_c_stops_a_long_analysis(self):
        # SIGINT a second into an analysis of brick.png at 1024 cosines (over 20 s to the end
        # here; it used to run to the end): a KeyboardInterrupt at its next step.
        seconds = interrupted_after(self, "", "lrpnoise.analyze(sys.argv[1], cosines=1024)", "brick.png", 1.0,
                                    timeout=120)
        self.assertLess(seconds, 6.0)

    def test_ctrl_c_stops_a_long_sample(self):
        # SIGINT half a second into 20 M points (14 s here, where it used to run to the end): a
        # KeyboardInterrupt within a round of 1 M points.
        setup = ("m = lrpnoise.analyze(sys.argv[1])\n"
                 "p = np.random.default_rng(1).uniform(0, 1000, (20_000_000, 2))")
        self.assertLess(interrupted_after(self, setup, "m.sample(p)", GREY, 0.5), 3.0)

    def check(self, model, width, height, origin, scale, footprints=None, **kwargs):
        points = pixel_centres(width, height, origin, scale)
        image = model.render(width, height, origin=origin, scale=scale, aov=("height", "gradient"),
                             filter="none" if footprints is None else "box", **kwargs)
        values, heights = model.sample(points, footprints, gradient=True, **kwargs)
        c = len(model.channels)
        self.assertEqual(values.shape, (width * height, c))
        self.assertEqual(heights.shape, (width * height, 3))
        self.assertEqual(values.dtype, np.float32)
        errors = (relative_error(values, image[:, :, :c]), relative_error(heights[:, :1], image[:, :, c:c + 1]),
                  relative_error(heights[:, 1:], image[:, :, c + 1:]))
        print("[sample vs render] %s %s%s: values %.1e, height %.1e, gradient %.1e of the std"
              % (model.channels, kwargs, "" if footprints is None else " under a footprint", *errors), file=sys.stderr)
        self.assertLess(errors[0], VALUE_TOLERANCE)
        self.assertLess(errors[1], VALUE_TOLERANCE)
        self.assertLess(errors[2], GRADIENT_TOLERANCE)
        self.assertTrue(np.array_equal(bits(values), bits(model.sample(points, footprints, **kwargs))))
        return errors

    def test_sample_equals_render_at_pixel_centres(self):
        for image in (GREY, COLOUR):
            model = lrpnoise.analyze(example(image))
            with self.subTest(image=image):
                self.check(model, 64, 48, (1000.25, -37.5), 0.7)
                self.check(model, 40, 30, (-5000, 20), 1.3, seed=11, layer="structure+shift", turbulence=3)
                self.check(model, 40, 30, (7, 7), 1.0, layer="noise")

    def test_sample_under_a_footprint_equals_the_box_filter(self):
        # sqrt(2) texture units per pixel: pixel_footprint() is (1, 1) exactly, a footprint level of
        # the point evaluator (lrp/engine.h), so both prepare the same filter.
        scale = 2 ** 0.5
        self.assertEqual(lrpnoise.pixel_footprint(scale), (1.0, 1.0))
        self.assertEqual(lrpnoise.pixel_footprint(0.5, 3.0), (0.0, float(np.float32(8 ** 0.5))))
        for image in (GREY, COLOUR):
            model = lrpnoise.analyze(example(image))
            with self.subTest(image=image):
                self.check(model, 48, 40, (300.5, 20), scale, footprints=lrpnoise.pixel_footprint(scale))
                # Per point, the same.
                per_point = np.tile(lrpnoise.pixel_footprint(scale), (48 * 40, 1))
                self.check(model, 48, 40, (300.5, 20), scale, footprints=per_point)
        # A footprint filters: the values spread less than unfiltered ones.
        points = pixel_centres(64, 64, (0, 0), 4.0)
        self.assertLess(model.sample(points, (8, 8)).std(), 0.8 * model.sample(points).std())

    def test_sample_is_the_same_whatever_the_order_batch_and_threads(self):
        model = lrpnoise.analyze(example(COLOUR))
        rng = np.random.default_rng(4)
        points = rng.uniform(-1e4, 1e4, (10000, 2))
        footprints = rng.uniform(0, 3, (10000, 2))
        values, heights = model.sample(points, footprints, True, threads=2)
        order = rng.permutation(len(points))
        shuffled, shuffled_heights = model.sample(points[order], footprints[order], True, threads=1)
        self.assertTrue(np.array_equal(bits(values[order]), bits(shuffled)))
        self.assertTrue(np.array_equal(bits(heights[order]), bits(shuffled_heights)))
        few = model.sample(points[123:130], footprints[123:130])
        self.assertTrue(np.array_equal(bits(values[123:130]), bits(few)))
        # Any numeric array, any layout: float32 points are read as the doubles they are.
        as_list = model.sample(points[:5].tolist(), footprints[:5].tolist())
        self.assertTrue(np.array_equal(bits(values[:5]), bits(as_list)))
        fortran = model.sample(np.asfortranarray(points[:50]), footprints[:50])
        self.assertTrue(np.array_equal(bits(values[:50]), bits(fortran)))


if __name__ == "__main__":
    main()
