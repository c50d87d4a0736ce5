# SPDX-License-Identifier: BSD-3-Clause
"""Checks the layering of src/ (docs/layout.md): each layer includes only itself and the layers
below it, public headers include only public headers, the core library includes no image I/O,
and no include cycle exists among the library's files. Prints one line per violation and exits 1.

Run as: python3 tools/check_layers.py SOURCE_DIR
"""
import os
import re
import sys

# Layer -> the layers it may include, itself included.
ALLOWED = {
    "core": {"core"},
    "eval": {"core", "eval"},
    "analysis": {"core", "eval", "engine", "analysis"},
    "engine": {"core", "eval", "engine"},
    "io": {"core", "eval", "io"},
}
# The public headers (src/include/lrp) and the layer each belongs to; lrp.h includes them all.
PUBLIC = {"image.h": "core", "model.h": "core", "evaluate.h": "eval", "analysis.h": "analysis",
          "engine.h": "engine", "lrp.h": "all"}
# Unit tests may make their models by analysis and evaluate them, whatever their layer (never
# with the engine or io, unless they are theirs).
TEST_EXTRA = {"eval", "analysis"}
IMAGE_IO = re.compile(r"^(OpenImageIO|OpenColorIO|OpenEXR|Imath)/")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def layer_of_include(name, quote):
    """The layer an include names, or None for the standard library and third parties."""
    if name.startswith("lrp/"):
        return PUBLIC.get(name[4:], "unknown")
    first = name.split("/")[0]
    if quote == '"' and first in ALLOWED:
        return first
    return None


def main(root):
    src = os.path.join(root, "src")
    errors = []
    graph = {}
    for dirpath, _, files in os.walk(src):
        for f in sorted(files):
            if not f.endswith((".h", ".cpp")):
                continue
            path = os.path.join(dirpath, f)
            rel = os.path.relpath(path, src)
            parts = rel.split(os.sep)
            public = parts[0] == "include"
            layer = PUBLIC.get(f, "unknown") if public else parts[0]
            if not public and layer not in ALLOWED:
                continue
            test = f.endswith("_test.cpp")
            key = "lrp/" + f if public else rel
            graph.setdefault(key, [])
            with open(path, encoding="utf-8") as fh:
                for number, line in enumerate(fh, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    quote, name = m.groups()
                    where = "src/%s:%d: " % (rel, number)
                    if IMAGE_IO.match(name) and layer != "io":
                        errors.append(where + "the %s layer includes image I/O (%s)" % (layer, name))
                        continue
                    target = layer_of_include(name, quote)
                    if target is None:
                        if quote == '"' and not test:
                            errors.append(where + "includes \"%s\", which names no layer" % name)
                        continue
                    if public and not name.startswith("lrp/"):
                        errors.append(where + "a public header includes the internal \"%s\"" % name)
                        continue
                    graph[key].append(name)
                    if target == "unknown":
                        errors.append(where + "includes <%s>, which is no public header" % name)
                    elif target == "all":
                        errors.append(where + "includes the umbrella <lrp/lrp.h>; include the layer's header")
                    elif layer != "all" and target not in ALLOWED[layer] | (TEST_EXTRA if test else set()):
                        errors.append(where + "the %s layer includes %s (%s), which is not below it"
                                      % (layer, name, target))
    # Include cycles among the library's own files.
    state = {}

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for nxt in graph.get(node, []):
            if state.get(nxt) == 1:
                errors.append("include cycle: " + " -> ".join(stack[stack.index(nxt):] + [nxt]))
            elif state.get(nxt) is None and nxt in graph:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if state.get(node) is None:
            visit(node, [])
    for e in errors:
        print(e)
    print("check_layers: %d files, %d violations" % (len(graph), len(errors)))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
