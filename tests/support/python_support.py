# SPDX-License-Identifier: BSD-3-Clause
"""What the Python module's tests (python/*_test.py) share: the build tree's lrpnoise, the
`lrpnoise` command beside it, the bundled examples, EXRs read by channel name.

The tests run as `python3 -P python/X_test.py` with PYTHONPATH=<build>/python, LRPNOISE (the
command), LRP_DATA (data/) and LRP_TEST_CACHE (the command tests' model cache) set by CMake. -P
keeps python/ (which holds the package's sources, not its compiled module) off sys.path.
"""
import os
import subprocess
import sys
import unittest

import numpy as np

import lrpnoise  # the build tree's (PYTHONPATH), imported before this folder joins sys.path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import model_cache  # noqa: E402
from image_files import TempDirCase, read_channels, write_image  # noqa: E402,F401  (write_image: for the tests)

# The bundled examples the tests use (small: analyses take 0.1 s), and the options of the models
# the command analyses for them (model_cache keeps one per build; every test asks for these).
GREY, COLOUR = "fabric_quilted_grey_96.png", "rust_peeling_96.png"
GREY_OPTIONS = ("--strata", "3", "--structure", "0", "--histogram", "off", "--grey")
COLOUR_OPTIONS = ("--cosines", "30", "--colors", "4", "--seed", "7", "--structure", "0.5", "--max-kb", "32")

LRPNOISE = os.environ["LRPNOISE"]
DATA = os.environ["LRP_DATA"]
# The compiled package, not python/lrpnoise/ (the sources, which have no module).
assert os.path.exists(lrpnoise._lrpnoise.__file__), lrpnoise.__file__


def example(name):
    """A bundled example: data/NAME or data/textures/NAME."""
    path = os.path.join(DATA, name)
    return path if os.path.exists(path) else os.path.join(DATA, "textures", name)


def run(*args, timeout=300):
    return subprocess.run([LRPNOISE, *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)


def read_exr(path):
    """The channels of an EXR by name."""
    return read_channels(path)[0]


def bits(a):
    """An array's float32 bits, for equality that tells -0 from 0 and sees NaNs."""
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


class Case(TempDirCase):
    def cli_model(self, image, *options):
        """The command's model of a bundled example (analysed once per build: model_cache)."""
        out = self.path("cli_%d.lrp" % len(os.listdir(self.dir)))
        r = model_cache.analysed(LRPNOISE, example(image), out, *options)
        self.assertTrue(r is None or r.returncode == 0, r and r.stderr)
        return out

    def cli_error(self, *args):
        """The one-line message the command prints for `args` (which must fail)."""
        r = run(*args)
        self.assertNotEqual(r.returncode, 0, r.stdout)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        prefix = "lrpnoise: error: "
        self.assertTrue(lines[0].startswith(prefix), lines[0])
        return lines[0][len(prefix):]

    def assertRaisesMessage(self, kind, message, call, *args, **kwargs):
        """`call` raises exactly `kind` with exactly `message`."""
        with self.assertRaises(kind) as caught:
            call(*args, **kwargs)
        self.assertIs(type(caught.exception), kind, caught.exception)
        self.assertEqual(str(caught.exception), message)


def main():
    unittest.main(verbosity=2)
