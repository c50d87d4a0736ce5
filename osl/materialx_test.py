# SPDX-License-Identifier: BSD-3-Clause
"""`lrpnoise export-mtlx` in MaterialX's own tools and in Cycles (docs/materialx.md).

MaterialX's Python package (PyPI `materialx`, pinned in tools/quickstart.sh) validates the node's
document and a material that uses it, and its OSL generator (genosl) writes shaders of node graphs
that read the node. Blender's Cycles compiles those shaders and renders them on the plane of the
OSL tests. They are compared with `lrpnoise render` unfiltered at pixel centres (the OSL contract,
1e-4 of the std), and with the shader of `lrpnoise export-osl` under the same pixel footprints,
filtered.

Run as: BPY_PYTHON materialx_test.py LRPNOISE REF_DIR [--artifacts DIR] [unittest args]
The generation runs in a child process that does not import bpy: the wheel bundles a MaterialX of
its own, and the two would meet in one process.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

LRPNOISE = None
REF = None
ARTIFACTS = None
REPORT = {}
SIZE = 48
UNFILTERED_TOL = 1e-4  # of the texture's standard deviation (docs/osl.md)
SHADER_TOL = 1e-4      # the generated shader against the exported one, filtered
# A colour model with value tables, a grey one with turbulence, one with a lattice.
MODELS = {"colour_hist_auto": 0.0, "grey_r03_turbulence": 5.0, "lattice_r1": 0.0}


# The child: MaterialX only ------------------------------------------------------------------------

def generate(mtlx, out_dir, scale, turbulence, filtered, snapped, outputs):
    """Validates the node's document, writes a material that uses it (material.mtlx), and for each
    output name a node graph reading the node at texcoord = the object position (snapped to
    floor + 1/2 or not) whose OSL genosl writes into out_dir/<output>.osl, with MaterialX's OSL
    headers beside it. Prints a JSON summary."""
    import MaterialX as mx
    import MaterialX.PyMaterialXGenShader as mxg
    import MaterialX.PyMaterialXGenOsl as mxo

    search = mx.getDefaultDataSearchPath()
    search.append(os.path.dirname(os.path.abspath(mtlx)))
    stdlib = mx.createDocument()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), mx.getDefaultDataSearchPath(), stdlib)
    node_doc = mx.createDocument()
    mx.readFromXmlFile(node_doc, mtlx)
    summary = {"mtlx_version": mx.getVersionString()}
    # The node's document with the standard library (its texcoord's default, UV0, is defined there).
    checked = mx.createDocument()
    checked.importLibrary(stdlib)
    checked.importLibrary(node_doc)
    valid, message = checked.validate()
    summary["node_document_valid"], summary["node_document_message"] = bool(valid), message
    nodedefs = node_doc.getNodeDefs()
    assert len(nodedefs) == 1, "the document holds %d nodedefs" % len(nodedefs)
    category = nodedefs[0].getNodeString()
    summary["node"] = category
    summary["inputs"] = [(i.getName(), i.getType()) for i in nodedefs[0].getInputs()]
    summary["outputs"] = [(o.getName(), o.getType()) for o in nodedefs[0].getOutputs()]

    # A material as an artist's graph has it: the node's colour into a standard_surface, its
    # normal into the surface's normal. Written plain (material.mtlx, beside the node's document)
    # and validated with the libraries.
    def add_material(doc):
        tex = doc.addNode(category, "texture", "multioutput")
        surface = doc.addNode("standard_surface", "surface", "surfaceshader")
        for name, kind, output in (("base_color", "color3", "out"), ("normal", "vector3", "normal")):
            i = surface.addInput(name, kind)
            i.setConnectedNode(tex)
            i.setOutputString(output)
        return doc.addMaterialNode("lrpnoise_material", surface)

    os.makedirs(out_dir, exist_ok=True)
    plain = mx.createDocument()
    add_material(plain)
    mx.writeToXmlFile(plain, os.path.join(out_dir, "material.mtlx"))
    material = mx.createDocument()
    material.importLibrary(stdlib)
    material.importLibrary(node_doc)
    mat = add_material(material)
    valid, message = material.validate()
    summary["material_valid"], summary["material_message"] = bool(valid), message

    gen = mxo.OslShaderGenerator.create()
    context = mxg.GenContext(gen)
    context.registerSourceCodeSearchPath(search)
    shader = gen.generate("material", mat, context)
    summary["material_osl_bytes"] = len(shader.getSourceCode(mxg.PIXEL_STAGE))

    for output in outputs:
        doc = mx.createDocument()
        doc.importLibrary(stdlib)
        doc.importLibrary(node_doc)
        graph = doc.addNodeGraph("NG_" + output)
        position = graph.addNode("position", "position", "vector3")
        position.setInputValue("space", "object")
        at = position
        if snapped:
            floor = graph.addNode("floor", "floor", "vector3")
            floor.setConnectedNode("in", position)
            centre = graph.addNode("add", "centre", "vector3")
            centre.setConnectedNode("in1", floor)
            centre.setInputValue("in2", mx.Vector3(0.5, 0.5, 0.5))
            at = centre
        uv = graph.addNode("convert", "uv", "vector2")
        uv.setConnectedNode("in", at)
        node = graph.addNode(category, "texture", "multioutput")
        node.setConnectedNode("texcoord", uv)
        node.setInputValue("scale", float(scale))
        node.setInputValue("turbulence", float(turbulence))
        node.setInputValue("filter", bool(filtered))
        out = graph.addOutput("out", dict(summary["outputs"])[output])
        out.setConnectedNode(node)
        out.setOutputString(output)
        valid, message = doc.validate()
        assert valid, message
        shader = gen.generate("mx_" + output, out, context)
        with open(os.path.join(out_dir, output + ".osl"), "w") as f:
            f.write(shader.getSourceCode(mxg.PIXEL_STAGE))
    # genosl's shaders include MaterialX's OSL headers ("mx_funcs.h" and what it includes).
    include = os.path.join(os.path.dirname(mx.__file__), "libraries", "stdlib", "genosl", "include")
    for name in os.listdir(include):
        shutil.copy(os.path.join(include, name), out_dir)
    print(json.dumps(summary))


# The parent: Cycles ------------------------------------------------------------------------------

def main_tests():
    sys.path.insert(0, os.path.join(ROOT, "tests", "support"))
    import cycles_scene
    import image_files
    import numpy as np

    def run(*args):
        return subprocess.run([LRPNOISE, *map(str, args)], capture_output=True, text=True, timeout=300,
                              stdin=subprocess.DEVNULL)

    def read_exr(path):
        return image_files.read_channels(path)[0]

    def render(shader, output, work, tag, snap=False, inputs=None):
        """The shader's `output` emitted on the plane, SIZE x SIZE, rows flipped to texture y."""
        nt, emission = cycles_scene.plane_scene(SIZE, SIZE, 1, os.path.join(work, tag + ".exr"), filter_width=0.01)
        script = cycles_scene.script_node(nt, shader)
        if "Vector" in script.inputs:
            vector = nt.nodes.new("ShaderNodeTexCoord").outputs["Object"]
            if snap:
                vector = cycles_scene.snap_to_pixel_centres(nt, vector)
            nt.links.new(vector, script.inputs["Vector"])
        for name, value in (inputs or {}).items():
            script.inputs[name].default_value = value
        nt.links.new(script.outputs[output], emission.inputs["Color"])
        cycles_scene.bpy.ops.render.render(write_still=True)
        ch = read_exr(os.path.join(work, tag + ".exr"))
        return np.stack([ch[c][::-1] for c in ("R", "G", "B")], axis=-1)

    class MaterialXNode(unittest.TestCase):
        @classmethod
        def setUpClass(cls):
            cls.tmp = tempfile.mkdtemp(prefix="lrp_mtlx_test_")

        @classmethod
        def tearDownClass(cls):
            if ARTIFACTS:
                os.makedirs(ARTIFACTS, exist_ok=True)
                with open(os.path.join(ARTIFACTS, "materialx_report.json"), "w") as f:
                    json.dump(REPORT, f, indent=1, sort_keys=True)
            shutil.rmtree(cls.tmp, ignore_errors=True)

        def export(self, name):
            mtlx = os.path.join(self.tmp, name, name + ".mtlx")
            os.makedirs(os.path.dirname(mtlx), exist_ok=True)
            r = run("export-mtlx", os.path.join(REF, name + ".lrp"), "-o", mtlx)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(os.path.isfile(os.path.join(self.tmp, name, name + "_genosl.osl")))
            return mtlx

        def generate(self, mtlx, out_dir, scale, turbulence, filtered, snapped, outputs):
            r = subprocess.run([sys.executable, os.path.abspath(__file__), "--generate", mtlx, out_dir, str(scale),
                                str(turbulence), str(int(filtered)), str(int(snapped)), ",".join(outputs)],
                               capture_output=True, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stderr)
            return json.loads(r.stdout.strip().splitlines()[-1])

        def test_document_and_material_validate(self):
            mtlx = self.export("colour_hist_auto")
            s = self.generate(mtlx, os.path.join(self.tmp, "validate"), 1.0, 0.0, True, False, [])
            REPORT["validate"] = s
            self.assertTrue(s["node_document_valid"], s["node_document_message"])
            self.assertTrue(s["material_valid"], s["material_message"])
            self.assertEqual(s["node"], "lrpnoise_colour_hist_auto")
            self.assertEqual([n for n, _ in s["inputs"]], ["texcoord", "scale", "origin", "seed", "layer",
                                                          "turbulence", "filter", "bumpstrength"])
            self.assertEqual(s["outputs"], [["out", "color3"], ["height", "float"], ["normal", "vector3"]])
            self.assertGreater(s["material_osl_bytes"], 0)
            if ARTIFACTS:
                os.makedirs(ARTIFACTS, exist_ok=True)
                shutil.copy(mtlx, os.path.join(ARTIFACTS, "colour_hist_auto.mtlx"))
                shutil.copy(os.path.join(self.tmp, "validate", "material.mtlx"),
                            os.path.join(ARTIFACTS, "material.mtlx"))

        def test_generated_shader_renders_the_cli_texture(self):
            # Unfiltered at the pixel centres: the node through genosl against the reference
            # evaluator, colour and height.
            for name, turbulence in MODELS.items():
                with self.subTest(model=name):
                    mtlx = self.export(name)
                    out_dir = os.path.join(self.tmp, name, "unfiltered")
                    self.generate(mtlx, out_dir, 1.0, turbulence, False, True, ["out", "height"])
                    cli = os.path.join(self.tmp, name + "_cli.exr")
                    r = run("render", os.path.join(REF, name + ".lrp"), "-o", cli, "--size", "%dx%d" % (SIZE, SIZE),
                            "--filter", "none", "--engine", "reference", "--turbulence", turbulence, "--aov", "height")
                    self.assertEqual(r.returncode, 0, r.stderr)
                    ch = read_exr(cli)
                    names = [n for n in ("R", "G", "B") if n in ch] or ["Y"] * 3
                    ref = np.stack([ch[n] for n in names], axis=-1)
                    colour = render(os.path.join(out_dir, "out.osl"), "out", self.tmp, name + "_mx")
                    height = render(os.path.join(out_dir, "height.osl"), "out", self.tmp, name + "_mxh")[..., 0]
                    self.assertGreater(float(ref.std()), 1e-3)
                    std = np.maximum(ref.reshape(-1, 3).std(axis=0), 1e-12)
                    err = np.abs(colour - ref) / std
                    herr = np.abs(height - ch["height"]) / max(float(ch["height"].std()), 1e-12)
                    REPORT[name + "_unfiltered"] = {"max_std": float(err.max()), "height_max_std": float(herr.max())}
                    print("%s unfiltered: max %.2e of the std, height %.2e" % (name, err.max(), herr.max()),
                          file=sys.stderr)
                    self.assertLessEqual(err.max(), UNFILTERED_TOL)
                    self.assertLessEqual(herr.max(), UNFILTERED_TOL)

        def test_generated_shader_matches_the_exported_one_filtered(self):
            # Where Cycles' samples fall, with their derivatives: the same footprints reach both
            # shaders, so the node must give the exported shader's filtered values.
            for name, turbulence in MODELS.items():
                for scale in (4.0,):
                    with self.subTest(model=name, scale=scale):
                        mtlx = self.export(name)
                        out_dir = os.path.join(self.tmp, name, "filtered")
                        self.generate(mtlx, out_dir, scale, turbulence, True, False, ["out"])
                        osl = os.path.join(self.tmp, name + ".osl")
                        r = run("export-osl", os.path.join(REF, name + ".lrp"), "-o", osl)
                        self.assertEqual(r.returncode, 0, r.stderr)
                        exported = render(osl, "Color", self.tmp, name + "_osl",
                                          inputs={"Scale": scale, "Turbulence": turbulence, "Filter": True})
                        colour = render(os.path.join(out_dir, "out.osl"), "out", self.tmp, name + "_mxf")
                        self.assertGreater(float(exported.std()), 1e-3, "a flat render: the shader did not run")
                        std = np.maximum(exported.reshape(-1, 3).std(axis=0), 1e-12)
                        err = np.abs(colour - exported) / std
                        REPORT["%s_filtered_s%g" % (name, scale)] = {"max_std": float(err.max())}
                        print("%s filtered scale %g: max %.2e of the std against export-osl" % (name, scale, err.max()),
                              file=sys.stderr)
                        self.assertLessEqual(err.max(), SHADER_TOL)

    return MaterialXNode


if __name__ == "__main__":
    args = sys.argv[1:]
    if args and args[0] == "--generate":
        mtlx, out_dir, scale, turbulence, filtered, snapped, outputs = args[1:8]
        generate(mtlx, out_dir, float(scale), float(turbulence), filtered == "1", snapped == "1",
                 [o for o in outputs.split(",") if o])
        sys.exit(0)
    if "--artifacts" in args:
        i = args.index("--artifacts")
        ARTIFACTS = os.path.abspath(args[i + 1])
        del args[i:i + 2]
    LRPNOISE, REF = os.path.abspath(args[0]), os.path.abspath(args[1])
    MaterialXNode = main_tests()
    unittest.main(argv=[sys.argv[0]] + args[2:], verbosity=2)
