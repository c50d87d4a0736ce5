# SPDX-License-Identifier: BSD-3-Clause
"""python.trace_test: Model.trace against `lrpnoise trace`'s EXR (bit for bit), its keywords
against the command's options (one table: trace/trace_request.h), and its errors.

Run as: python3 -P python/trace_test.py (PYTHONPATH, LRPNOISE, LRP_DATA: see tests/support/python_support.py)
"""
import ast
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
from python_support import COLOUR, COLOUR_OPTIONS, GREY, Case, bits, main, read_exr, run  # noqa: E402

import lrpnoise  # noqa: E402

# A quad with UVs, for uv mapping from a file.
QUAD_OBJ = ("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")

# The command's trace options that are not the frame's (run control), and --size (width, height).
RUN_ONLY = {"--model", "-o", "--output", "--frames", "--resume", "--preview", "--stats", "--size", "-h", "--help"}


class Trace(Case):
    def test_trace_is_the_commands_exr_bit_for_bit(self):
        obj = self.path("quad.obj")
        with open(obj, "w") as f:
            f.write(QUAD_OBJ)
        cases = [
            (None, dict(spp=2), ("--spp", "2")),
            (None, dict(shape="torus", mapping="triplanar", material="ggx", roughness=0.3, spp=3, seed=5,
                        aov=("albedo", "normal", "depth", "uv", "height"), turntable=4, bump=0.5, threads=1,
                        out_colorspace="sRGB", environment="constant", light_angle=10),
             ("--shape", "torus", "--mapping", "triplanar", "--material", "ggx", "--roughness", "0.3", "--spp", "3",
              "--seed", "5", "--aov", "albedo,normal,depth,uv,height", "--turntable", "4", "--frames", "3",
              "--bump", "0.5", "--threads", "1", "--out-colorspace", "sRGB", "--environment", "constant",
              "--light-angle", "10")),
            (obj, dict(spp=1, projection="orthographic", elevation=0, azimuth=0, texture_scale=50, filter="none",
                       aov="uv"),
             ("--spp", "1", "--projection", "orthographic", "--elevation", "0", "--azimuth", "0",
              "--texture-scale", "50", "--filter", "none", "--aov", "uv")),
        ]
        frames = {1: 3}  # the turntable case traces its frame 3
        for image, analysis in ((GREY, ()), (COLOUR, COLOUR_OPTIONS)):
            model_path = self.cli_model(image, *analysis)
            model = lrpnoise.Model.read(model_path)
            for k, (mesh, kwargs, args) in enumerate(cases):
                with self.subTest(image=image, case=k):
                    out = self.path("t.####.exr" if "turntable" in kwargs else "t.exr")
                    mesh_args = (mesh,) if mesh else ()
                    r = run("trace", "--model", model_path, *mesh_args, "-o", out, "--size", "72x40", *args)
                    self.assertEqual(r.returncode, 0, r.stderr)
                    exr = read_exr(out.replace("####", "%04d" % frames.get(k, 1)))
                    ours = model.trace(72, 40, mesh, frame=frames.get(k, 1), **kwargs)
                    names = model.trace_channel_names(kwargs.get("aov", ()))
                    self.assertEqual(sorted(names), sorted(exr))
                    self.assertEqual(ours.shape, (40, 72, len(names)))
                    self.assertEqual(ours.dtype, np.float32)
                    self.assertGreater(float(ours[:, :, 3].mean()), 0.05)  # the mesh is in view
                    for c, name in enumerate(names):
                        self.assertTrue(np.array_equal(bits(ours[:, :, c]), bits(exr[name])), name)

    def test_every_option_of_the_command_is_a_keyword(self):
        # From the command's --help: each frame option is a keyword of trace() ('_' for '-'), and
        # all of them at their defaults give the defaults' frame.
        r = run("trace", "--help")
        self.assertEqual(r.returncode, 0, r.stderr)
        options = set(re.findall(r"(?m)^\s+(-[-\w]+)", r.stdout)) - RUN_ONLY
        self.assertGreater(len(options), 20)
        defaults = dict(shape="sphere", spp=2, threads=0, seed=None, mapping="uv", texture_scale=0, filter="box",
                        bump=0, projection="perspective", camera_distance=0, fov=30, elevation=20, azimuth=30,
                        ortho_height=0, turntable=0, orbit="object", material="lambert", roughness=0.4,
                        light_intensity=3, light_angle=3, light_elevation=45, light_azimuth=-40, environment="sky",
                        environment_intensity=0.35, aov=(), out_colorspace=None)
        self.assertEqual({"--" + k.replace("_", "-") for k in defaults}, options)
        # The type stub lists the same keywords, with the same defaults.
        with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "lrpnoise", "__init__.pyi")) as f:
            stub = ast.parse(f.read())
        model_class = next(n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == "Model")
        method = next(n for n in model_class.body if isinstance(n, ast.FunctionDef) and n.name == "trace")
        stubbed = {a.arg: ast.literal_eval(d) for a, d in zip(method.args.kwonlyargs, method.args.kw_defaults)}
        self.assertEqual(stubbed.pop("frame"), 1)
        self.assertEqual(stubbed, dict(defaults, spp=16))
        model = lrpnoise.Model.read(self.cli_model(GREY))
        self.assertTrue(np.array_equal(bits(model.trace(24, 16, **defaults)), bits(model.trace(24, 16, spp=2))))
        # An option changes the frame.
        self.assertFalse(np.array_equal(bits(model.trace(24, 16, spp=2, azimuth=31)),
                                        bits(model.trace(24, 16, spp=2))))

    def test_errors_name_the_option(self):
        model = lrpnoise.Model.read(self.cli_model(GREY))
        trace = model.trace
        self.assertRaisesMessage(TypeError, "trace() got an unexpected keyword argument 'colour'", trace, 8, 8,
                                 colour=1)
        self.assertRaisesMessage(ValueError, "--fov must be a finite number in 0.1..170", trace, 8, 8,
                                 fov=200)
        self.assertRaisesMessage(ValueError, "--spp must be an integer in 1..65536", trace, 8, 8, spp=0)
        self.assertRaisesMessage(ValueError, '--mapping "cylinder" is not one of uv, triplanar, object', trace, 8,
                                 8, mapping="cylinder")
        self.assertRaisesMessage(ValueError, '--size "0x8" is not WxH with sides in 1..16384', trace, 0, 8)
        self.assertRaisesMessage(ValueError, "frame must be in 1..4 (the turntable's frames)", trace, 8, 8,
                                 turntable=4, frame=5)
        self.assertRaisesMessage(ValueError, "frame must be in 1..1 (the turntable's frames)", trace, 8, 8, frame=2)
        self.assertRaises(TypeError, trace, 8, 8, spp="2")
        self.assertRaises(TypeError, trace, 8, 8, material=1)
        missing = self.path("none.obj")
        self.assertRaisesMessage(OSError, missing + ": No such file or directory", trace, 8, 8, missing)
        broken = self.path("broken.obj")
        with open(broken, "w") as f:
            f.write("this is not a mesh\n")
        with self.assertRaises(ValueError) as caught:
            trace(8, 8, broken, mapping="triplanar")
        self.assertIn("broken.obj", str(caught.exception))
        # The same messages as the command's (which prints them after "lrpnoise: error: ").
        self.assertEqual(self.cli_error("trace", "--model", self.cli_model(GREY), "-o", self.path("o.exr"), "--fov",
                                        "200"), "--fov must be a finite number in 0.1..170")
        obj = self.path("nouv.obj")
        with open(obj, "w") as f:
            f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
        self.assertRaisesMessage(ValueError, '"%s" has no UVs: use --mapping triplanar or --mapping object' % obj,
                                 trace, 8, 8, obj)


if __name__ == "__main__":
    main()
