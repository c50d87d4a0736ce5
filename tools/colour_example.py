# SPDX-License-Identifier: BSD-3-Clause
"""Writes the colour example the tests and benchmarks use: the three bundled CC0 photographs as
the channels of one 512 x 512 8-bit PNG (R = brick, G = 0.8 grass, B = 0.6 gravel).

Run as: /usr/bin/python3 tools/colour_example.py DATA_DIR OUT.png
"""
import os
import sys

import numpy as np


def write(data, out):
    import OpenImageIO as oiio  # here: a caller may set OIIO_LIBRARY_PATH before importing it

    planes = [oiio.ImageBuf(os.path.join(data, n)).get_pixels(oiio.FLOAT)[:, :, 0]
              for n in ("brick.png", "grass.png", "gravel.png")]
    rgb = np.stack([planes[0], 0.8 * planes[1], 0.6 * planes[2]], axis=2).astype(np.float32)
    h, w, _ = rgb.shape
    buf = oiio.ImageBuf(oiio.ImageSpec(w, h, 3, oiio.UINT8))
    buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, 3), rgb)
    if not buf.write(out):
        raise SystemExit("colour_example: " + buf.geterror())


if __name__ == "__main__":
    write(sys.argv[1], sys.argv[2])
