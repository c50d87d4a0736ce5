# SPDX-License-Identifier: BSD-3-Clause
"""lrpnoise: Local Random-Phase noise by example (Gilet et al. 2014), from Python.

Analyse an example texture into a compact spectral model, inspect it, render any region of the
unbounded texture into numpy, or evaluate it at any points (docs/python.md):

    import lrpnoise
    model = lrpnoise.analyze("brick.png")           # or a numpy array (uint8: sRGB, float: linear)
    model.write("brick.lrp")
    pixels = lrpnoise.Model.read("brick.lrp").render(1024, 1024, origin=(5000, 0))
    values = model.sample(points)                    # N x 2 texture positions -> N x C

Errors raise ValueError (bad arguments, bad model contents) or OSError (files) with the messages
of the `lrpnoise` command.
"""
# The compiled module holds everything; this file only names it as the package.
from ._lrpnoise import Model, __version__, analyze, isa, ocio_config, pixel_footprint

__all__ = ["Model", "analyze", "pixel_footprint", "ocio_config", "isa", "__version__"]
