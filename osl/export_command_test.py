# SPDX-License-Identifier: BSD-3-Clause
"""`lrpnoise export-osl` and `export-mtlx`: the shader's and the MaterialX node's text, their
repeatability and their errors (osl_test.py and materialx_test.py render them in Cycles).

Run as: /usr/bin/python3 export_command_test.py LRPNOISE DATA_DIR [unittest args]
(Debian's python3 has numpy and the OpenImageIO bindings.)
"""
import os
import re
import sys
import unittest


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
import command_case  # noqa: E402
from command_case import Case, run  # noqa: E402

LRPNOISE = None
DATA = None


class ExportOsl(Case):
    """`lrpnoise export-osl`: the shader's text (tests/osl_test.py renders it in Cycles)."""

    REF = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "ref")

    def test_one_self_contained_shader_per_model(self):
        for name in ("grey_r0", "grey_r03_turbulence", "colour_r03", "grey_hist_auto", "colour_hist_auto", "lattice_r1"):
            with self.subTest(model=name):
                model, out = os.path.join(self.REF, name + ".lrp"), self.path(name + ".osl")
                r = run("export-osl", model, "-o", out)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn("shader " + name, r.stdout)
                with open(out) as f:
                    text = f.read()
                self.assertTrue(text.startswith("// SPDX-License-Identifier: BSD-3-Clause\n"))
                self.assertIn("shader %s(" % name, text)
                self.assertNotIn("#include", text)  # the evaluator is pasted in, not included
                left = re.findall(r"@[A-Z]+@", text)
                self.assertEqual(left, [], "placeholders left in the shader")
                for param in ("point Vector = P", "float Scale = 1.0", "int Seed = 7", "int Layer = 0",
                              "float Turbulence = 0.0", "int Filter = 1", "float BumpStrength = 1.0",
                              "normal NormalIn = N", "output color Color", "output float Value",
                              "output float Height", "output normal Normal", "output float Alpha"):
                    self.assertIn(param, text)
                colour = name.startswith("colour") or name == "lattice_r1"
                self.assertIn("#define LRP_COLOUR %d" % (1 if colour else 0), text)
                # The same model gives the same shader, byte for byte (on the models whose export
                # takes under a second or two: grey_hist_auto's and lattice_r1's take 2 to 4 s).
                if name in ("grey_hist_auto", "lattice_r1"):
                    continue
                os.makedirs(self.path("again"), exist_ok=True)
                again = self.path(os.path.join("again", name + ".osl"))
                self.assertEqual(run("export-osl", model, "-o", again).returncode, 0)
                with open(again) as f:
                    self.assertTrue(f.read() == text, "a second export differs")

    def test_shader_names(self):
        model = os.path.join(self.REF, "grey_r0.lrp")
        out = self.path("9 bad-name.osl")
        r = run("export-osl", model, "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("shader lrpnoise_9_bad_name", r.stdout)
        good = self.path("g.osl")
        r = run("export-osl", model, "-o", good, "--shader-name", "StoneWall_2")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(good) as f:
            self.assertIn("shader StoneWall_2(", f.read())
        for bad in ("", "2stone", "stone wall", "float", "lrp_stone", "a-b", "x" * 65, "M_PI", "OSL_VERSION"):
            with self.subTest(name=bad):
                r = run("export-osl", model, "-o", self.path("n.osl"), "--shader-name", bad)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertFails(r, "--shader-name", output=self.path("n.osl"))

    def test_bad_input(self):
        with open(os.path.join(self.REF, "grey_r0.lrp"), "rb") as f:
            good = f.read()
        corrupt = self.path("corrupt.lrp")
        with open(corrupt, "wb") as f:
            f.write(good[:200] + bytes([good[200] ^ 1]) + good[201:])
        out = self.path("o.osl")
        self.assertFails(run("export-osl", self.path("missing.lrp"), "-o", out), "missing.lrp", output=out)
        self.assertFails(run("export-osl", corrupt, "-o", out), "checksum", output=out)
        self.assertFails(run("export-osl", os.path.join(self.REF, "grey_r0.lrp"), "-o",
                             self.path("no/such/folder/o.osl")), "o.osl")
        # The model itself is not an output.
        copy = self.path("copy.lrp")
        with open(copy, "wb") as f:
            f.write(good)
        r = run("export-osl", copy, "-o", copy)
        self.assertNotEqual(r.returncode, 0)
        with open(copy, "rb") as f:
            self.assertEqual(f.read(), good)

    def test_refuses_a_model_too_large_for_a_shader(self):
        # --structure 1 keeps every phase: 1.5 MB of structure terms for a 512 px example.
        model = self.model("brick.png", "--structure", "1")
        out = self.path("big.osl")
        self.assertFails(run("export-osl", model, "-o", out), "KB", "--max-kb", output=out)


class ExportMtlx(Case):
    """`lrpnoise export-mtlx`: the MaterialX node's document and its genosl implementation
    (osl/materialx_test.py validates them with MaterialX and renders them in Cycles)."""

    REF = ExportOsl.REF

    def test_document_and_implementation(self):
        for name in ("grey_r0", "colour_hist_auto"):
            with self.subTest(model=name):
                model, out = os.path.join(self.REF, name + ".lrp"), self.path(name + ".mtlx")
                r = run("export-mtlx", model, "-o", out)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn("node lrpnoise_" + name, r.stdout)
                with open(out) as f:
                    doc = f.read()
                with open(self.path(name + "_genosl.osl")) as f:
                    osl = f.read()
                self.assertIn('<nodedef name="ND_lrpnoise_%s" node="lrpnoise_%s"' % (name, name), doc)
                self.assertIn('file="%s_genosl.osl" function="mx_lrpnoise_%s"' % (name, name), doc)
                self.assertIn('<input name="seed" type="integer" value="7"', doc)
                self.assertTrue("void mx_lrpnoise_%s(vector2 texcoord" % name in osl)
                self.assertTrue("#define LRP_MATERIALX 1" in osl)
                self.assertEqual(re.findall(r"@[A-Z_]+@", osl), [], "placeholders left")
                # Same model, same bytes; and export-osl's shader is unchanged by the function form.
                os.makedirs(self.path("again"), exist_ok=True)
                self.assertEqual(run("export-mtlx", model, "-o", self.path("again/" + name + ".mtlx")).returncode, 0)
                with open(self.path("again/" + name + "_genosl.osl")) as f:
                    self.assertTrue(f.read() == osl)
                r = run("export-osl", model, "-o", self.path(name + ".osl"))
                with open(self.path(name + ".osl")) as f:
                    self.assertIn("#define LRP_MATERIALX 0", f.read())

    def test_bad_input(self):
        model = os.path.join(self.REF, "grey_r0.lrp")
        out = self.path("n.mtlx")
        implementation = self.path("n_genosl.osl")
        for bad in ("2stone", "float", "lrp_x"):
            with self.subTest(name=bad):
                r = run("export-mtlx", model, "-o", out, "--node-name", bad)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertFails(r, "--node-name", output=out)
                self.assertFalse(os.path.exists(implementation))
        r = run("export-mtlx", model, "-o", self.path("n.xml"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertFails(r, ".mtlx", output=self.path("n.xml"))
        self.assertFails(run("export-mtlx", self.path("missing.lrp"), "-o", out), "missing.lrp", output=out)
        self.assertFalse(os.path.exists(implementation))
        self.assertFails(run("export-mtlx", model, "-o", self.path("no/such/o.mtlx")), "o.mtlx")
        big = self.model("brick.png", "--structure", "1")
        self.assertFails(run("export-mtlx", big, "-o", out), "KB", "--max-kb", output=out)
        self.assertFalse(os.path.exists(implementation))


if __name__ == "__main__":
    LRPNOISE, DATA = command_case.configure(sys.argv)
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
