# SPDX-License-Identifier: BSD-3-Clause
"""The OSL mirror in a real host: shaders written by `lrpnoise export-osl`, compiled by Cycles'
OSL compiler and rendered by Cycles on the CPU (Blender as a Python module, the `bpy` wheel),
against the CLI's renders of the same models (docs/osl.md, "Tests").

Run as: BPY_PYTHON osl_test.py LRPNOISE REF_DIR [--report FILE.json] [unittest args]
(BPY_PYTHON: a Python with the bpy wheel; tools/quickstart.sh makes one under the build folder.)

The scene: an orthographic camera over a plane whose object coordinates are texture pixels, an
Emission shader fed by the exported shader's Color, its Height and Normal written to AOVs, one
sample per pixel, the smallest pixel filter. Cycles jitters a sample inside the pixel even then,
so the unfiltered scenes snap Vector to the pixel centre with Math nodes (which also leaves it
without derivatives: unfiltered); the filtered ones move it to the pixel centre with a fixture
shader that keeps its derivatives (tests/support/pixel_centre.osl), since a structured texture's
filtered value can change by a percent of its deviation over Cycles' jitter at scale 16.
"""
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "support"))
import cycles_scene  # noqa: E402  (bpy, and the wheel's bundled site-packages on sys.path)
import model_cache  # noqa: E402
from cycles_scene import _cycles  # noqa: E402
import OpenImageIO as oiio  # noqa: E402

LRPNOISE = None
REF = None
REPORT = {}
REPORT_PATH = None

# The golden-vector models the issue names, and what each render covers.
MODELS = ["grey_r0", "grey_r03_turbulence", "colour_r03", "grey_hist_auto", "colour_hist_auto", "lattice_r1",
          "grey_steep_table", "grey_skewed", "colour_tables_turbulence", "shift_large"]
LAYERS = {"all": 0, "noise": 1, "structure": 2, "structure+shift": 3}
SIZE = 96          # pixels per side of a render
UNFILTERED_TOL = 1e-4   # of the texture's standard deviation (issue #14)
FILTERED_TOL = 1e-2
NORMAL_TOL = 1e-3
PIXEL_CENTRE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "support", "pixel_centre.osl")


def run(*args, timeout=300):
    return subprocess.run([LRPNOISE, *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)


def read_exr(path):
    """{channel name: H x W float32} of an EXR, by ImageInput (no cache)."""
    inp = oiio.ImageInput.open(path)
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    pixels = np.asarray(inp.read_image(oiio.FLOAT), dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)
    inp.close()
    return {name: pixels[:, :, i] for i, name in enumerate(spec.channelnames)}


class Host:
    """A Cycles scene over SIZE x SIZE texture pixels: pixel (i, j) from the top shows Vector =
    (i + 1/2, SIZE - j - 1/2, 0) object units (snapped), texture x = Vector.x * Scale."""

    def __init__(self, work):
        self.work = work

    def render(self, shader, inputs, snap, out, output="Color"):
        """One output of the shader (Color, Height or Normal) as H x W x 3, and Cycles' seconds.
        snap: True, Vector at the pixel centre without derivatives; "centre", at the pixel centre
        with its derivatives; False, where Cycles' sample falls."""
        nt, emission = cycles_scene.plane_scene(SIZE, SIZE, 1, out, filter_width=0.01)
        coords = nt.nodes.new("ShaderNodeTexCoord")
        script = cycles_scene.script_node(nt, shader)
        vector = coords.outputs["Object"]
        if snap == "centre":
            centre = cycles_scene.script_node(nt, PIXEL_CENTRE)
            nt.links.new(vector, centre.inputs["In"])
            vector = centre.outputs["Out"]
        elif snap:
            vector = cycles_scene.snap_to_pixel_centres(nt, vector)
        nt.links.new(vector, script.inputs["Vector"])
        for name, value in inputs.items():
            script.inputs[name].default_value = value
        if output == "Normal":
            # Through (N + 1) / 2: an emission colour need not keep negative values.
            encode = nt.nodes.new("ShaderNodeVectorMath")
            encode.operation = "MULTIPLY_ADD"
            encode.inputs[1].default_value = (0.5, 0.5, 0.5)
            encode.inputs[2].default_value = (0.5, 0.5, 0.5)
            nt.links.new(script.outputs["Normal"], encode.inputs[0])
            nt.links.new(encode.outputs[0], emission.inputs["Color"])
        else:
            nt.links.new(script.outputs[output], emission.inputs["Color"])
        start = time.time()
        cycles_scene.bpy.ops.render.render(write_still=True)
        seconds = time.time() - start
        channels = read_exr(out)
        # Rows from the top of the image: flip, so that row j shows texture y = (j + 1/2) Scale.
        rgb = np.stack([channels[c][::-1] for c in ("R", "G", "B")], axis=-1)
        if output == "Normal":
            rgb = 2.0 * rgb - 1.0
        return rgb, seconds



def exported(model, out):
    """`lrpnoise export-osl model -o out`, made once per build (the six suites share them)."""
    r = model_cache.produced(LRPNOISE, ["export-osl", model, "-o", "{out}", "--shader-name",
                                        os.path.splitext(os.path.basename(out))[0]], out, [model])
    assert r is None or r.returncode == 0, r.stderr


def cli_render(model, out, scale, layer, turbulence, filtered, origin=(0.0, 0.0)):
    """The reference evaluator's render (the contract's side) of what the shader is asked, made
    once per build (the suites and their tests ask for some renders again)."""
    r = model_cache.produced(LRPNOISE, ["render", model, "-o", "{out}", "--size", "%dx%d" % (SIZE, SIZE), "--scale",
                                        scale, "--layer", layer, "--turbulence", turbulence, "--filter",
                                        "box" if filtered else "none", "--aov", "height,normal",
                                        "--origin=%.17g,%.17g" % origin, "--engine", "reference"], out, [model])
    assert r is None or r.returncode == 0, r.stderr
    ch = read_exr(out)
    colour_names = [n for n in ("R", "G", "B") if n in ch] or ["Y"]
    colour = np.stack([ch[n] for n in colour_names], axis=-1)
    if colour.shape[-1] == 1:
        colour = np.repeat(colour, 3, axis=-1)
    return {"colour": colour, "height": ch["height"], "normal": np.stack([ch["N.X"], ch["N.Y"], ch["N.Z"]], axis=-1)}


class OslParity(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.host = Host(cls.tmp.name)
        cls.shaders, cls.std, cls.height_std = {}, {}, {}
        for name in MODELS:
            path = os.path.join(cls.tmp.name, name + ".osl")
            exported(os.path.join(REF, name + ".lrp"), path)
            cls.shaders[name] = path
            # The texture's standard deviation per channel: the unit of every tolerance.
            ref = cli_render(os.path.join(REF, name + ".lrp"), os.path.join(cls.tmp.name, name + "_std.exr"), 1.0,
                             "all", 0, False)
            cls.std[name] = ref["colour"].reshape(-1, 3).std(axis=0)
            cls.height_std[name] = max(float(ref["height"].std()), 1e-12)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()
        if REPORT_PATH:
            with open(REPORT_PATH, "w") as f:
                json.dump(REPORT, f, indent=1, sort_keys=True)

    def compare(self, name, layer, scale, turbulence, filtered, snap, with_normal=False, origin=(0.0, 0.0)):
        model = os.path.join(REF, name + ".lrp")
        tag = "%s_%s_s%g_t%g_%s" % (name, layer.replace("+", "_"), scale, turbulence, "box" if filtered else "none")
        if origin != (0.0, 0.0):
            tag += "_at%g_%g" % origin
        ref = cli_render(model, os.path.join(self.tmp.name, tag + "_cli.exr"), scale, layer, turbulence, filtered,
                         origin)
        # The texture position is (Vector - Origin).xy * Scale: Origin at -origin / Scale puts
        # the render's top-left corner at texture `origin`.
        inputs = {"Scale": float(scale), "Layer": LAYERS[layer], "Turbulence": float(turbulence),
                  "Filter": 1 if filtered else 0, "BumpStrength": 1.0,
                  "Origin": (-origin[0] / scale, -origin[1] / scale, 0.0)}
        out = os.path.join(self.tmp.name, tag + "_osl.exr")
        colour, seconds = self.host.render(self.shaders[name], inputs, snap, out)
        height = self.host.render(self.shaders[name], inputs, snap, out, "Height")[0][..., 0]
        normal = self.host.render(self.shaders[name], inputs, snap, out, "Normal")[0] if with_normal else None
        std = np.maximum(self.std[name], 1e-12)
        err = np.abs(colour - ref["colour"]) / std
        # The height in units of the texture's: a colour model's is its index channel, whose
        # standard deviation the CLI's all-layer render gives.
        herr = np.abs(height - ref["height"]) / self.height_std[name]
        entry = {"max_std": float(err.max()), "rms_std": float(np.sqrt((err ** 2).mean())),
                 "height_max_std": float(herr.max()), "cycles_s": seconds}
        if with_normal:
            # OSL's normal is in the plane's space, y along the texture's y; the CLI's in the
            # image's tangent space, y up the image, against the texture's y.
            nerr = np.abs(normal * np.array([1.0, -1.0, 1.0], dtype=np.float32) - ref["normal"])
            entry.update(normal_max=float(nerr.max()), normal_rms=float(np.sqrt((nerr ** 2).mean())))
        REPORT[tag] = entry
        print("%-46s max %.2e rms %.2e std, height max %.2e%s (Cycles %.2f s)" %
              (tag, entry["max_std"], entry["rms_std"], entry["height_max_std"],
               ", normal max %.2e" % entry["normal_max"] if with_normal else "", seconds), file=sys.stderr)
        return entry

    def test_unfiltered_every_layer(self):
        # Every layer of every model at 1 texture unit per pixel (turbulence on the structured
        # grey one, as its golden vectors have it), at every pixel centre.
        for name in MODELS:
            for layer in LAYERS:
                turbulence = 5.0 if name == "grey_r03_turbulence" else 0.0
                with self.subTest(model=name, layer=layer):
                    e = self.compare(name, layer, 1.0, turbulence, False, True)
                    self.assertLessEqual(e["max_std"], UNFILTERED_TOL)
                    self.assertLessEqual(e["height_max_std"], UNFILTERED_TOL)

    def test_unfiltered_far_from_the_origin(self):
        # Near |P| = 1e4 (the range the OSL mirror promises with float positions): the cells'
        # offsets are exact remainders, the raster's coordinate is reduced before it is scaled,
        # and the shift decisions are exact below 2^15 texels.
        for name in ("grey_r0", "grey_r03_turbulence", "grey_steep_table", "colour_tables_turbulence", "lattice_r1",
                     "shift_large"):
            for layer in ("all", "structure+shift"):
                turbulence = 5.0 if name in ("grey_r03_turbulence", "colour_tables_turbulence") else 0.0
                with self.subTest(model=name, layer=layer):
                    e = self.compare(name, layer, 1.0, turbulence, False, True, origin=(9000.0, 9000.0))
                    self.assertLessEqual(e["max_std"], UNFILTERED_TOL)
                    self.assertLessEqual(e["height_max_std"], UNFILTERED_TOL)

    def test_normal_follows_the_gradient(self):
        for name in ("grey_r03_turbulence", "colour_hist_auto", "grey_hist_auto", "lattice_r1"):
            with self.subTest(model=name):
                e = self.compare(name, "all", 1.0, 5.0 if name == "grey_r03_turbulence" else 0.0, False, True, True)
                self.assertLessEqual(e["normal_max"], NORMAL_TOL)

    def test_normal_through_the_derivatives(self):
        # Vector with its derivatives (not snapped): the surface-gradient path of the bump.
        for name in ("grey_r03_turbulence", "colour_hist_auto", "lattice_r1"):
            with self.subTest(model=name):
                e = self.compare(name, "all", 1.0, 0.0, False, False, True)
                self.assertLessEqual(e["normal_max"], NORMAL_TOL)

    def test_filtered_by_the_footprint(self):
        # Vector at the pixel centre with its derivatives: the shader's footprint against
        # `render --filter box`.
        for name in MODELS:
            for scale in (4.0, 16.0):
                with self.subTest(model=name, scale=scale):
                    e = self.compare(name, "all", scale, 0.0, True, "centre")
                    self.assertLessEqual(e["max_std"], FILTERED_TOL)


class OslShaderFile(unittest.TestCase):
    def test_every_exported_shader_compiles(self):
        with tempfile.TemporaryDirectory() as tmp:
            for name in MODELS:
                # The parity suites' exports (made once per build: an export prepares a view per
                # footprint level, seconds for some models).
                osl = os.path.join(tmp, name + ".osl")
                exported(os.path.join(REF, name + ".lrp"), osl)
                start = time.time()
                self.assertTrue(_cycles.osl_compile(osl, os.path.join(tmp, name + ".oso")), name)
                REPORT["compile_s_" + name] = time.time() - start


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--report" in args:
        i = args.index("--report")
        REPORT_PATH = args[i + 1]
        del args[i:i + 2]
    LRPNOISE, REF = args[0], args[1]
    unittest.main(argv=[sys.argv[0]] + args[2:], verbosity=2)
