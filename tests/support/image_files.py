# SPDX-License-Identifier: BSD-3-Clause
"""Images in and out of the command and Python tests (tests/cli_test.py, python/*_test.py), through
OpenImageIO's Python bindings, and a test case with a temporary folder of its own."""
import os
import tempfile
import unittest

import numpy as np
import OpenImageIO as oiio


def read_pixels(path):
    # ImageInput, not ImageBuf: ImageBuf reads through OIIO's ImageCache, which may serve a file
    # rewritten under the same name (a test's second render) from its first read.
    inp = oiio.ImageInput.open(path)
    assert inp is not None, path
    spec = inp.spec()
    px = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    inp.close()
    assert px is not None and px.size > 0, path
    return px.reshape(spec.height, spec.width, spec.nchannels), spec


def read_channels(path):
    """A file's channels by name (OpenEXR stores them sorted: read them by name, not by order)."""
    px, spec = read_pixels(path)
    return {name: px[:, :, i] for i, name in enumerate(spec.channelnames)}, spec


def write_image(path, array, fmt="float"):
    array = np.ascontiguousarray(array, dtype=np.float32)
    if array.ndim == 2:
        array = array[:, :, None]
    h, w, c = array.shape
    buf = oiio.ImageBuf(oiio.ImageSpec(w, h, c, fmt))
    buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, c), array)
    assert buf.write(path), buf.geterror()


class TempDirCase(unittest.TestCase):
    """A test case with a temporary folder, self.dir; self.path(name) names a file in it."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.dir, name)
