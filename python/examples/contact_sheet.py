# SPDX-License-Identifier: BSD-3-Clause
"""Batch example of the lrpnoise module (docs/python.md): analyse every texture of a folder into a
model, and write a contact sheet with OpenImageIO: each example beside a render of twice its
extent (box-filtered), labelled with its model's figures.

    /usr/bin/python3 contact_sheet.py FOLDER MODELS_DIR SHEET.png [--cell PX] [--columns N] [--cosines J]

The analyses run on a thread pool: lrpnoise releases the GIL while it works, so they share the
cores.
"""
import argparse
import concurrent.futures
import os
import sys
import time

import numpy as np
import OpenImageIO as oiio

import lrpnoise

EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".exr")


def analyse(path, models, cosines):
    t = time.perf_counter()
    model = lrpnoise.analyze(path, cosines=cosines)
    seconds = time.perf_counter() - t
    model.write(os.path.join(models, os.path.splitext(os.path.basename(path))[0] + ".lrp"))
    return model, seconds


def display(pixels):
    """Scene-linear pixels (H x W x 1 or 3) to an sRGB ImageBuf of 3 channels, for the sheet."""
    if pixels.shape[2] == 1:
        pixels = np.repeat(pixels, 3, axis=2)
    h, w, _ = pixels.shape
    buf = oiio.ImageBuf(oiio.ImageSpec(w, h, 3, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, 3), np.ascontiguousarray(pixels, dtype=np.float32))
    return oiio.ImageBufAlgo.colorconvert(buf, "linear", "sRGB")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder")
    parser.add_argument("models")
    parser.add_argument("sheet")
    parser.add_argument("--cell", type=int, default=160, help="panel side in pixels")
    parser.add_argument("--columns", type=int, default=4, help="pairs per row")
    parser.add_argument("--cosines", type=int, default=50)
    args = parser.parse_args()
    paths = sorted(os.path.join(args.folder, f) for f in os.listdir(args.folder) if f.lower().endswith(EXTENSIONS))
    if not paths:
        sys.exit("contact_sheet: no textures in " + args.folder)
    os.makedirs(args.models, exist_ok=True)

    t = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(os.cpu_count()) as pool:
        jobs = [pool.submit(analyse, p, args.models, args.cosines) for p in paths]
        results = [j.result() for j in jobs]  # an error (OSError, ValueError) stops the batch here
    print("analysed %d textures in %.1f s" % (len(paths), time.perf_counter() - t))

    # A grid of pairs, `columns` to a row: the example, then the texture over twice its extent.
    cell, pad, label, columns = args.cell, 8, 18, args.columns
    rows = (len(paths) + columns - 1) // columns
    pair = 2 * cell + pad
    sheet = oiio.ImageBuf(oiio.ImageSpec(pad + columns * (pair + 2 * pad) - pad, pad + rows * (label + cell + pad), 3,
                                         oiio.FLOAT))
    oiio.ImageBufAlgo.fill(sheet, (0.12, 0.12, 0.12))
    for k, (path, (model, seconds)) in enumerate(zip(paths, results)):
        x = pad + (k % columns) * (pair + 2 * pad)
        y = pad + (k // columns) * (label + cell + pad) + label
        info = model.info()
        # The example as its file shows it, fitted to the panel.
        example = oiio.ImageBuf(path)
        grey = example.nchannels < 3
        example = oiio.ImageBufAlgo.channels(example, (0, 0, 0) if grey else (0, 1, 2))
        example = oiio.ImageBufAlgo.fit(example, roi=oiio.ROI(0, cell, 0, cell, 0, 1, 0, 3))
        oiio.ImageBufAlgo.paste(sheet, x, y, 0, 0, example)
        # The texture over twice the example's extent: a box-filtered render, scale > 1.
        side = max(info["input_width"], info["input_height"])
        render = model.render(cell, cell, scale=2.0 * side / cell, threads=0)
        oiio.ImageBufAlgo.paste(sheet, x + cell + pad, y, 0, 0, display(render))
        text = "%s  %s  %.1f KB" % (os.path.splitext(os.path.basename(path))[0],
                                     "%d colours" % len(info["palette"]["colours"]) if info["palette"] else "grey",
                                     info["kb"])
        # Labels need a font (Debian: fonts-dejavu-core); without one the sheet has none.
        oiio.ImageBufAlgo.render_text(sheet, x, y - 5, text, 12, "DejaVuSans", (0.9, 0.9, 0.9))
        print("%s: %dx%d, J = %d, %d strata, r = %.2f, %.1f KB, analysed in %.2f s" % (
            os.path.basename(path), info["input_width"], info["input_height"], info["cosines"],
            len(info["channels"][0]["strata"]),
            info["channels"][0]["structure"]["proportion"] if info["channels"][0]["structure"] else 0.0,
            info["kb"], seconds))
    out = oiio.ImageBuf(sheet.spec())
    oiio.ImageBufAlgo.copy(out, sheet, oiio.UINT8)
    if not out.write(args.sheet, oiio.UINT8):
        sys.exit("contact_sheet: " + out.geterror())
    print("wrote", args.sheet)


if __name__ == "__main__":
    main()
