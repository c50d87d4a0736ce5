# SPDX-License-Identifier: BSD-3-Clause
"""What the command tests of `lrpnoise` share (tests/cli_test.py and the suites beside their code:
trace/, glsl/, osl/): the executable and the data folder they run on, `run`, the `Case` base with
its bundled models and its one-line-error check, and a few-colour example.

A test script's main calls configure(sys.argv) (argv: SCRIPT LRPNOISE DATA_DIR [unittest args]).
"""
import os
import subprocess

import numpy as np

import model_cache
from image_files import TempDirCase, write_image

LRPNOISE = None
DATA = None


def configure(argv):
    """Sets the executable and the data folder from a script's arguments; returns both."""
    global LRPNOISE, DATA
    LRPNOISE, DATA = argv[1], argv[2]
    return LRPNOISE, DATA


def run(*args, timeout=300):
    return subprocess.run([LRPNOISE, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL)


class Case(TempDirCase):
    def model(self, image="brick.png", *extra):
        """The model of a bundled example, analysed once per build (support/model_cache.py)."""
        out = self.path("m.lrp")
        r = model_cache.analysed(LRPNOISE, os.path.join(DATA, image), out, *extra)
        self.assertTrue(r is None or r.returncode == 0, r and r.stderr)
        return out

    def assertFails(self, result, *words, output=None):
        """Non-zero exit, exactly one line on stderr containing every word, no output file."""
        self.assertNotEqual(result.returncode, 0, result.stdout)
        lines = result.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertTrue(lines[0].startswith("lrpnoise: error: "), lines[0])
        for w in words:
            self.assertIn(w, lines[0])
        if output:
            self.assertFalse(os.path.exists(output), output + " was left behind")
        leftovers = [f for f in os.listdir(self.dir) if ".tmp" in f]
        self.assertEqual(leftovers, [], "temporary files left behind")


def palette_png(path, n=128):
    """A few-colour texture (band-pass noise thresholded into 4 colours, shaded), 8-bit sRGB."""
    w = np.random.default_rng(5).standard_normal((n, n))
    fy, fx = np.fft.fftfreq(n)[:, None], np.fft.fftfreq(n)[None, :]
    a = np.real(np.fft.ifft2(np.fft.fft2(w) * np.exp(-(np.hypot(fx, fy) - 0.05) ** 2 / 2e-4)))
    pal = np.array([[0.1, 0.15, 0.4], [0.2, 0.55, 0.85], [0.85, 0.75, 0.5], [0.75, 0.2, 0.15]])
    idx = np.digitize(a, np.quantile(a, [0.3, 0.55, 0.8]))
    shade = 1 + 0.1 * np.sin(np.arange(n) / 9.0)[None, :, None]
    write_image(path, np.clip(pal[idx] * shade, 0, 1), "uint8")
