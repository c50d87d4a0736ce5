# SPDX-License-Identifier: BSD-3-Clause
"""`lrpnoise render --engine gpu`, `bench --engine gpu` and `info --gpu`: the GLSL mirror through
headless EGL (Mesa's llvmpipe where there is no GPU; docs/glsl.md).

Run as: /usr/bin/python3 gpu_command_test.py LRPNOISE DATA_DIR [unittest args]
(Debian's python3 has numpy and the OpenImageIO bindings.)
"""
import os
import resource
import subprocess
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
import command_case  # noqa: E402
from command_case import Case, palette_png, run  # noqa: E402
from image_files import read_channels  # noqa: E402

LRPNOISE = None
DATA = None


class Gpu(Case):
    """`--engine gpu` (the GLSL mirror through headless EGL; Mesa's llvmpipe where there is no GPU)."""

    def test_renders_what_the_fast_engine_renders(self):
        for image, extra in (("brick.png", ()), ("colour.png", ())):
            with self.subTest(image=image):
                if image == "colour.png":
                    palette_png(self.path("colour.png"), 96)
                    model = self.path("c.lrp")
                    self.assertEqual(run("analyze", self.path("colour.png"), "-o", model).returncode, 0)
                else:
                    model = self.model(image)
                for args in ([], ["--scale", "4", "--layer", "structure+shift"], ["--scale", "16"]):
                    gpu, fast = self.path("gpu.exr"), self.path("fast.exr")
                    common = ["--size", "96x64", "--origin", "-40.5,1000", "--aov", "height,gradient", *args]
                    r = run("render", model, "-o", gpu, "--engine", "gpu", *common)
                    self.assertEqual(r.returncode, 0, r.stderr)
                    self.assertEqual(run("render", model, "-o", fast, *common).returncode, 0)
                    a, spec = read_channels(gpu)
                    b, _ = read_channels(fast)
                    self.assertIn("gpu (", spec.getattribute("lrp:engine"))
                    colours = [c for c in ("Y", "R", "G", "B") if c in b]
                    sigma = max(float(b[c].std()) for c in colours)
                    for c in colours + ["height"]:
                        self.assertLessEqual(float(np.abs(a[c] - b[c]).max()), 1e-4 * sigma, (image, args, c))

    def test_lists_devices_and_names_a_missing_one(self):
        r = run("info", "--gpu")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertRegex(r.stdout, r"0: .*OpenGL")
        model = self.model()
        out = self.path("o.exr")
        self.assertFails(run("render", model, "-o", out, "--size", "16x16", "--engine", "gpu", "--gpu-device", "99"),
                         "--gpu-device 99", output=out)
        self.assertFails(run("bench", model, "--engine", "gpu", "--gpu-device", "99"), "--gpu-device 99")
        self.assertFails(run("render", model, "-o", out, "--size", "16x16", "--engine", "gpu", "--gpu-device", "-1"),
                         "--gpu-device", output=out)

    def test_a_driver_short_of_memory_says_so(self):
        # Under an address-space limit (a farm's memory cap) Mesa's EGL fails to start with
        # EGL_NOT_INITIALIZED, which alone reads as a missing driver: the message says memory.
        # (One BLAS thread: OpenBLAS, which OpenImageIO's dependencies load, spins at exit when its
        # threads cannot allocate under such a limit.)
        model = self.model()

        def limit():
            resource.setrlimit(resource.RLIMIT_AS, (650 << 20, 650 << 20))

        r = subprocess.run([LRPNOISE, "bench", model, "--engine", "gpu", "--size", "64x64", "--seconds", "0.1"],
                           capture_output=True, text=True, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"),
                           stdin=subprocess.DEVNULL, timeout=120, preexec_fn=limit)
        self.assertFails(r, "EGL could not initialise", "650 MB address-space limit", "out of memory")

    def test_no_device_is_one_line_and_no_file(self):
        # EGL without a vendor library (glvnd finds none: no device), and EGL whose driver is
        # missing (Mesa cannot load llvmpipe: its warnings stay off stderr).
        model = self.model()
        out = self.path("o.exr")
        for env, word in ((dict(__EGL_VENDOR_LIBRARY_DIRS=self.dir), "EGL"), (dict(LIBGL_DRIVERS_PATH=self.dir), "EGL")):
            with self.subTest(env=env):
                r = subprocess.run([LRPNOISE, "render", model, "-o", out, "--size", "16x16", "--engine", "gpu"],
                                   capture_output=True, text=True, env=dict(os.environ, **env),
                                   stdin=subprocess.DEVNULL, timeout=120)
                self.assertEqual(r.returncode, 1)
                self.assertFails(r, word, output=out)


if __name__ == "__main__":
    LRPNOISE, DATA = command_case.configure(sys.argv)
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
