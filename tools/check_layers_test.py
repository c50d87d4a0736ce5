# SPDX-License-Identifier: BSD-3-Clause
"""tools/check_layers.py on small trees made for each rule: each violation is found and named,
and a tree that keeps the rules passes.

Run as: python3 tools/check_layers_test.py
"""
import contextlib
import io
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_layers  # noqa: E402

TABLE = """# The source tree

| folder | holds | may include |
|---|---|---|
| `src/include/lrp/` | the public API | public API (its own layer and those below) |
| `src/core/` | core | core |
| `src/eval/` | eval | core, eval |
| `src/io/` | io | core, eval, io |
| `trace/` | the renderer | public API (the point evaluator), core |
| `glsl/` | the GPU engine | public API, eval, io (only `example.cpp`) |
| `tests/` | tests | anything |
| `docs/` | docs | nothing |
"""

GOOD = {
    "src/include/lrp/model.h": "#pragma once\n#include <vector>\n",
    "src/include/lrp/evaluate.h": "#pragma once\n#include <lrp/model.h>\n",
    "src/core/text.h": "#pragma once\n#include <lrp/model.h>\n",
    "src/eval/prefilter.h": "#pragma once\n#include <lrp/evaluate.h>\n#include \"src/core/text.h\"\n",
    "src/io/image.cpp": "#include <OpenImageIO/imageio.h>\n#include \"src/eval/prefilter.h\"\n",
    "trace/render.cpp": "#include <lrp/evaluate.h>\n#include \"src/core/text.h\"\n#include \"trace/render.h\"\n",
    "trace/render.h": "#pragma once\n",
    "trace/render_test.cpp": "#include \"tests/support/synthetic.h\"\n",
    "glsl/example.cpp": "#include \"src/io/image.h\"\n",
    "src/io/image.h": "#pragma once\n",
    "tests/support/synthetic.h": "#pragma once\n#include \"src/io/image.h\"\n",
}


class CheckLayers(unittest.TestCase):
    def check(self, extra=(), table=TABLE):
        """The checker's lines on GOOD with `extra` files added or replaced, and its exit."""
        with tempfile.TemporaryDirectory() as root:
            files = dict(GOOD)
            files.update(extra)
            files["docs/layout.md"] = table
            for path, text in files.items():
                os.makedirs(os.path.join(root, os.path.dirname(path)), exist_ok=True)
                with open(os.path.join(root, path), "w") as f:
                    f.write(text)
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                rc = check_layers.main(root)
            return rc, out.getvalue().splitlines()[:-1]

    def assertViolation(self, extra, *words, table=TABLE):
        rc, lines = self.check(extra, table)
        self.assertEqual(rc, 1, lines)
        self.assertEqual(len(lines), 1, lines)
        for w in words:
            self.assertIn(w, lines[0])

    def test_a_tree_that_keeps_the_rules_passes(self):
        self.assertEqual(self.check(), (0, []))

    def test_a_folder_includes_only_what_its_row_names(self):
        self.assertViolation({"trace/render.cpp": "#include \"src/eval/prefilter.h\"\n"},
                             "trace/render.cpp:1", "src/eval/", "does not allow")
        # An entry with `only` is for the files it names.
        self.assertViolation({"glsl/engine.cpp": "#include \"src/io/image.h\"\n"}, "glsl/engine.cpp:1", "src/io/")
        # `nothing`: no C++ of another folder.
        self.assertViolation({"docs/snippet.cpp": "#include \"src/core/text.h\"\n"}, "docs/snippet.cpp:1")

    def test_a_layer_includes_only_layers_below_it(self):
        self.assertViolation({"src/core/model.cpp": "#include \"src/eval/prefilter.h\"\n"}, "src/core/", "src/eval/")
        self.assertViolation({"src/include/lrp/engine.h": "#pragma once\n",
                              "src/include/lrp/model.h": "#pragma once\n#include <lrp/engine.h>\n"},
                             "public core header includes lrp/engine.h")
        self.assertViolation({"src/core/x.cpp": "#include <lrp/evaluate.h>\n"}, "the core layer includes lrp/evaluate.h")

    def test_public_headers_include_only_public_headers(self):
        self.assertViolation({"src/include/lrp/evaluate.h": "#pragma once\n#include \"src/core/text.h\"\n"},
                             "src/include/lrp/", "src/core/")

    def test_quoted_includes_are_paths_from_the_root(self):
        self.assertViolation({"trace/render.cpp": "#include \"render.h\"\n"}, "\"render.h\"",
                             "names no file from the repository root")
        self.assertViolation({"src/eval/prefilter.h": "#pragma once\n#include \"core/text.h\"\n"}, "\"core/text.h\"")

    def test_image_io_stays_in_io(self):
        self.assertViolation({"src/eval/x.cpp": "#include <OpenImageIO/imageio.h>\n"}, "image I/O")

    def test_every_folder_has_a_row(self):
        self.assertViolation({"plugins/new/p.cpp": "#include <lrp/model.h>\n"}, "plugins/new/p.cpp",
                             "no row in docs/layout.md")

    def test_unknown_names_in_the_table_and_cycles(self):
        self.assertViolation({}, "\"shaders\" names no folder", table=TABLE.replace("| core |\n", "| core, shaders |\n", 1))
        self.assertViolation({"src/core/a.h": "#include \"src/core/b.h\"\n", "src/core/b.h": "#include \"src/core/a.h\"\n"},
                             "include cycle")


if __name__ == "__main__":
    unittest.main(verbosity=2)
