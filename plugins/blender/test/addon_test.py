# SPDX-License-Identifier: BSD-3-Clause
"""The Blender add-on (plugins/blender/lrpnoise) in the bpy wheel, headless: built into a zip and
validated by Blender's own extension tool, installed from the zip into a throwaway user folder,
enabled, and its operator run on a bundled example; the node tree it makes is checked, its texture
rendered by Cycles on a plane against `lrpnoise render` of the same region (the OSL contract:
1e-4 of the std, unfiltered at pixel centres), re-analysed in place, and its errors checked to be
one-line reports (docs/blender.md).

Run as: BPY_PYTHON addon_test.py LRPNOISE [--artifacts DIR] [unittest args]
(DIR receives a lit render of the add-on's material, addon_render.png, and addon_report.json.)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

# Blender reads its user folder when bpy is imported: a throwaway one, so that the test installs
# into no one's configuration.
_USER = tempfile.mkdtemp(prefix="lrp_blender_user_")
os.environ["BLENDER_USER_RESOURCES"] = _USER

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "support"))
import cycles_scene  # noqa: E402  (bpy, and the wheel's bundled site-packages)
from cycles_scene import bpy  # noqa: E402
import numpy as np  # noqa: E402
import OpenImageIO as oiio  # noqa: E402
import image_files  # noqa: E402  (tests/support)

LRPNOISE = None
ARTIFACTS = None
REPORT = {}
EXAMPLE = os.path.join(ROOT, "data", "textures", "bark_256.png")  # the 256 px example
SIZE = 64            # pixels per side of the parity renders
UNFILTERED_TOL = 1e-4  # of the texture's standard deviation (the OSL contract, docs/osl.md)
MODULE = "bl_ext.user_default.lrpnoise"
EXTENSION_TOOL = os.path.join(os.path.dirname(os.path.dirname(bpy.__file__)), "..", "addons_core", "bl_pkg",
                              "cli", "blender_ext.py")


def read_exr(path):
    return image_files.read_channels(path)[0]


def cli_colour(model, out, seed, turbulence):
    """The reference evaluator's unfiltered render of SIZE x SIZE texture pixels at the origin: row
    j is texture y = j + 1/2."""
    r = subprocess.run([LRPNOISE, "render", model, "-o", out, "--size", "%dx%d" % (SIZE, SIZE), "--filter", "none",
                        "--engine", "reference", "--seed", str(seed), "--turbulence", "%g" % turbulence],
                       capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=300)
    assert r.returncode == 0, r.stderr
    ch = read_exr(out)
    names = [n for n in ("R", "G", "B") if n in ch] or ["Y"] * 3
    return np.stack([ch[n] for n in names], axis=-1)


def links_of(tree):
    return {(l.from_node.bl_idname, l.from_socket.identifier, l.to_node.bl_idname, l.to_socket.identifier)
            for l in tree.links}


class BlenderAddon(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lrp_addon_test_")
        # The zip, as a user gets it: built and validated by Blender's extension tool.
        cls.zip = os.path.join(cls.tmp, "lrpnoise.zip")
        for args in (["build", "--source-dir", os.path.join(ROOT, "plugins", "blender", "lrpnoise"),
                      "--output-filepath", cls.zip], ["validate", cls.zip]):
            r = subprocess.run([sys.executable, EXTENSION_TOOL, *args], capture_output=True, text=True, timeout=120)
            assert r.returncode == 0, "blender_ext %s: %s%s" % (args[0], r.stdout, r.stderr)
        # The plane of the OSL tests (object units = texture pixels), then a scene that does not
        # render OSL yet, so that the operator has to switch it. (Factory settings reset the
        # add-ons, so the scene comes first and the install after it.)
        cls.plane_tree, _ = cycles_scene.plane_scene(SIZE, SIZE, 1, os.path.join(cls.tmp, "frame.exr"),
                                                     filter_width=0.01)
        sc = bpy.context.scene
        sc.cycles.shading_system = False
        sc.render.engine = "BLENDER_WORKBENCH"
        r = bpy.ops.extensions.package_install_files(filepath=cls.zip, repo="user_default", enable_on_install=True)
        assert r == {"FINISHED"}, r
        assert MODULE in bpy.context.preferences.addons, list(bpy.context.preferences.addons.keys())
        cls.prefs = bpy.context.preferences.addons[MODULE].preferences
        cls.prefs.cli_path = LRPNOISE
        cls.prefs.output_dir = os.path.join(cls.tmp, "models")
        # A look-development material as Blender makes one: Principled BSDF into the output.
        cls.mat = bpy.data.materials.new("lookdev")
        cls.mat.use_nodes = True
        start = time.monotonic()
        r = bpy.ops.node.lrpnoise_add_texture(filepath=EXAMPLE, material="lookdev")
        REPORT["operator_s_256px"] = time.monotonic() - start
        assert r == {"FINISHED"}, r
        print("the operator on %s: %.2f s" % (os.path.basename(EXAMPLE), REPORT["operator_s_256px"]), file=sys.stderr)
        cls.script = next(n for n in cls.mat.node_tree.nodes if n.bl_idname == "ShaderNodeScript")

    @classmethod
    def tearDownClass(cls):
        if ARTIFACTS:
            os.makedirs(ARTIFACTS, exist_ok=True)
            with open(os.path.join(ARTIFACTS, "addon_report.json"), "w") as f:
                json.dump(REPORT, f, indent=1, sort_keys=True)
        shutil.rmtree(cls.tmp, ignore_errors=True)
        shutil.rmtree(_USER, ignore_errors=True)

    # The parity render: the add-on's Script node read at the plane's pixel centres through its own
    # Mapping node, its Color emitted.
    def render_colour(self, tag):
        tree = self.mat.node_tree
        nodes = tree.nodes
        mapping = next(n for n in nodes if n.bl_idname == "ShaderNodeMapping")
        coords = next(n for n in nodes if n.bl_idname == "ShaderNodeTexCoord")
        saved_links = links_of(tree)
        added = set(nodes)
        output = next(n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial")
        surface = output.inputs["Surface"].links[0].from_socket
        emission = nodes.new("ShaderNodeEmission")
        tree.links.new(cycles_scene.snap_to_pixel_centres(tree, coords.outputs["Object"]), mapping.inputs["Vector"])
        tree.links.new(self.script.outputs["Color"], emission.inputs["Color"])
        tree.links.new(emission.outputs[0], output.inputs["Surface"])
        scale, filt = self.script.inputs["Scale"].default_value, self.script.inputs["Filter"].default_value
        self.script.inputs["Scale"].default_value = 1.0
        self.script.inputs["Filter"].default_value = False
        plane = bpy.data.objects["plane"]
        plane.data.materials[0] = self.mat
        sc = bpy.context.scene
        sc.render.filepath = os.path.join(self.tmp, tag + ".exr")
        bpy.ops.render.render(write_still=True)
        ch = read_exr(sc.render.filepath)
        # Put the add-on's tree back as it made it.
        self.script.inputs["Scale"].default_value = scale
        self.script.inputs["Filter"].default_value = filt
        for node in [n for n in nodes if n not in added]:
            nodes.remove(node)
        tree.links.new(coords.outputs["UV"], mapping.inputs["Vector"])
        tree.links.new(surface, output.inputs["Surface"])
        self.assertEqual(links_of(tree), saved_links)
        # Cycles' rows run from the top of the image, +y up: flipped, row j shows y = j + 1/2.
        return np.stack([ch[c][::-1] for c in ("R", "G", "B")], axis=-1)

    def check_parity(self, tag):
        model = str(self.script["lrpnoise_model"])
        seed = int(self.script.inputs["Seed"].default_value)
        turbulence = float(self.script.inputs["Turbulence"].default_value)
        ref = cli_colour(model, os.path.join(self.tmp, tag + "_cli.exr"), seed, turbulence)
        colour = self.render_colour(tag)
        std = np.maximum(ref.reshape(-1, 3).std(axis=0), 1e-12)
        err = np.abs(colour - ref) / std
        REPORT[tag] = {"max_std": float(err.max()), "rms_std": float(np.sqrt((err ** 2).mean()))}
        print("%s: max %.2e rms %.2e of the std" % (tag, REPORT[tag]["max_std"], REPORT[tag]["rms_std"]),
              file=sys.stderr)
        self.assertLessEqual(err.max(), UNFILTERED_TOL, tag)

    # Tests (unittest runs them in name order: a_ ... e_).
    def test_a_node_tree(self):
        tree = self.mat.node_tree
        links = links_of(tree)
        for want in [("ShaderNodeTexCoord", "UV", "ShaderNodeMapping", "Vector"),
                     ("ShaderNodeMapping", "Vector", "ShaderNodeScript", "Vector"),
                     ("ShaderNodeScript", "Color", "ShaderNodeBsdfPrincipled", "Base Color"),
                     ("ShaderNodeScript", "Normal", "ShaderNodeBsdfPrincipled", "Normal"),
                     ("ShaderNodeBsdfPrincipled", "BSDF", "ShaderNodeOutputMaterial", "Surface")]:
            self.assertIn(want, links)
        self.assertEqual(self.script.mode, "INTERNAL")
        self.assertTrue(self.script.bytecode, "the shader was not compiled into the node")
        for name in ("Scale", "Seed", "Layer", "Turbulence", "Filter", "BumpStrength"):
            sock = self.script.inputs[name]
            self.assertFalse(sock.is_linked or sock.hide_value, name + " is not editable")
        # One UV unit shows 4 example widths (the operator's default Repeats).
        self.assertEqual(self.script.inputs["Scale"].default_value, 4.0 * 256)
        self.assertTrue(self.script.inputs["Filter"].default_value)
        sc = bpy.context.scene
        self.assertEqual((sc.render.engine, sc.cycles.device, sc.cycles.shading_system), ("CYCLES", "CPU", True))
        self.assertTrue(os.path.isfile(str(self.script["lrpnoise_model"])))

    def test_b_renders_the_cli_texture(self):
        self.check_parity("parity_defaults")

    def test_c_reanalysis_replaces_the_shader_in_place(self):
        tree = self.mat.node_tree
        self.script.inputs["Seed"].default_value = 7
        self.script.inputs["Turbulence"].default_value = 2.5
        before_links, before_nodes = links_of(tree), len(tree.nodes)
        before_source = self.script.script.as_string()
        tree.nodes.active = self.script
        r = bpy.ops.node.lrpnoise_reanalyse(material="lookdev", analyze_options="--structure 0")
        self.assertEqual(r, {"FINISHED"})
        self.assertNotEqual(self.script.script.as_string(), before_source)
        self.assertEqual((links_of(tree), len(tree.nodes)), (before_links, before_nodes))
        self.assertEqual(self.script.inputs["Seed"].default_value, 7)
        self.assertEqual(self.script.inputs["Turbulence"].default_value, 2.5)
        self.assertEqual(self.script["lrpnoise_options"], "--structure 0")
        self.check_parity("parity_reanalysed_seed7_turbulence2.5")

    def test_c2_a_second_texture_of_the_image_has_files_of_its_own(self):
        # Blender fills an operator's unset properties from its last run unless they skip saving:
        # the image and the material must not come back.
        props = bpy.ops.node.lrpnoise_add_texture.get_rna_type().properties
        for name in ("filepath", "material"):
            self.assertTrue(props[name].is_skip_save, name)
        other = bpy.data.materials.new("second")
        other.use_nodes = True
        r = bpy.ops.node.lrpnoise_add_texture(filepath=EXAMPLE, material="second", analyze_options="--structure 0")
        self.assertEqual(r, {"FINISHED"})
        script = next(n for n in other.node_tree.nodes if n.bl_idname == "ShaderNodeScript")
        self.assertNotEqual(script["lrpnoise_model"], self.script["lrpnoise_model"])
        self.assertNotEqual(script.script, self.script.script)
        self.assertTrue(os.path.isfile(str(self.script["lrpnoise_model"])))
        bpy.data.materials.remove(other)

    def test_d_errors_are_one_line_reports(self):
        bad = os.path.join(self.tmp, "not_an_image.png")
        with open(bad, "w") as f:
            f.write("not a png\n")
        cases = [
            ({"filepath": EXAMPLE}, {"cli_path": os.path.join(self.tmp, "missing", "lrpnoise")},
             "not an executable file"),
            ({"filepath": EXAMPLE}, {"cli_path": ""}, "not on PATH"),
            ({"filepath": bad}, {}, "not_an_image.png"),
            ({"filepath": os.path.join(self.tmp, "absent.png")}, {}, "no image file"),
            ({"filepath": EXAMPLE, "analyze_options": "--strata 99"}, {}, "strata"),
            ({"filepath": EXAMPLE, "analyze_options": '"unclosed'}, {}, "cannot be read"),
            ({"filepath": EXAMPLE, "material": "absent"}, {}, "no material"),
            ({"material": "lookdev"}, {}, "no image"),
        ]
        path = os.environ.get("PATH", "")
        tree = self.mat.node_tree
        nodes = len(tree.nodes)
        try:
            for args, prefs, needle in cases:
                with self.subTest(args=args, prefs=prefs):
                    self.prefs.cli_path = prefs.get("cli_path", LRPNOISE)
                    os.environ["PATH"] = "/nonexistent" if "cli_path" in prefs else path
                    args = dict({"material": "lookdev"}, **args)
                    tree.nodes.active = self.script  # not an Image Texture node
                    with self.assertRaises(RuntimeError) as caught:
                        bpy.ops.node.lrpnoise_add_texture(**args)
                    message = str(caught.exception).strip()
                    self.assertTrue(message.startswith("Error: lrpnoise: "), message)
                    self.assertEqual(len(message.splitlines()), 1, message)
                    self.assertNotIn("Traceback", message)
                    self.assertIn(needle, message)
                    self.assertEqual(len(tree.nodes), nodes, "a failed run left nodes behind")
        finally:
            self.prefs.cli_path = LRPNOISE
            os.environ["PATH"] = path

    def test_e_lit_render(self):
        # The add-on's material as an artist sees it: a UV-mapped sphere and plane under a sun,
        # Cycles, saved for the closing note (ARTIFACTS/addon_render.png).
        if not ARTIFACTS:
            self.skipTest("no --artifacts folder")
        sc = bpy.context.scene
        for obj in list(sc.collection.objects):
            if obj.type == "MESH":
                bpy.data.objects.remove(obj)
        bpy.ops.mesh.primitive_plane_add(size=4.0, location=(0, 0, 0))
        bpy.context.active_object.data.materials.append(self.mat)
        bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=0.8, location=(0, 0, 0.8))
        bpy.ops.object.shade_smooth()
        bpy.context.active_object.data.materials.append(self.mat)
        sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
        sun.data.energy = 4.0
        sun.rotation_euler = (0.9, 0.0, 0.6)
        sc.collection.objects.link(sun)
        world = sc.world
        world.use_nodes = True
        world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.45, 0.55, 0.7, 1.0)
        world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.5
        cam = bpy.data.objects["cam"]
        cam.data.type = "PERSP"
        cam.location = (3.6, -3.6, 2.8)
        target = bpy.data.objects.new("target", None)
        target.location = (0.0, 0.0, 0.5)
        sc.collection.objects.link(target)
        aim = cam.constraints.new("TRACK_TO")
        aim.target = target
        aim.track_axis, aim.up_axis = "TRACK_NEGATIVE_Z", "UP_Y"
        sc.render.resolution_x, sc.render.resolution_y = 320, 240
        sc.render.threads = 2  # the parity frames take 1; this one is 16 samples of 320 x 240
        sc.cycles.samples = 16
        sc.cycles.max_bounces = 2
        sc.cycles.filter_width = 1.5
        sc.view_settings.view_transform = "AgX"
        sc.render.image_settings.file_format = "PNG"
        sc.render.image_settings.color_depth = "8"
        sc.render.filepath = os.path.join(ARTIFACTS, "addon_render.png")
        start = time.monotonic()
        bpy.ops.render.render(write_still=True)
        REPORT["lit_render_s"] = time.monotonic() - start
        pixels = read_exr_png(sc.render.filepath)
        # The texture shows: the render is not flat (a failed shader renders its constant default).
        self.assertGreater(float(pixels.std()), 0.02)


def read_exr_png(path):
    buf = oiio.ImageBuf(path)
    return np.asarray(buf.get_pixels(oiio.FLOAT))


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--artifacts" in args:
        i = args.index("--artifacts")
        ARTIFACTS = os.path.abspath(args[i + 1])
        del args[i:i + 2]
    LRPNOISE = os.path.abspath(args[0])
    unittest.main(argv=[sys.argv[0]] + args[1:], verbosity=2)
