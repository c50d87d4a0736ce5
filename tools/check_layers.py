# SPDX-License-Identifier: BSD-3-Clause
"""Checks the includes of every C++ file against the folder table of docs/layout.md: each folder
includes only itself and what its row's "may include" column names; a quoted include is a path
from the repository root (the one include root); every folder with C++ has a row; in src/, public
headers include only public headers of their own layer or below, the layers below io/ include no
image I/O, and no include cycle exists. Prints one line per violation and exits 1.

Run as: python3 tools/check_layers.py SOURCE_DIR
"""
import os
import re
import subprocess
import sys

# The layers of src/ and the public headers (src/include/lrp), with the layer each belongs to;
# lrp.h includes them all.
LAYERS = ("core", "eval", "analysis", "engine", "io")
BELOW = {"core": {"core"}, "eval": {"core", "eval"}, "analysis": {"core", "eval", "engine", "analysis"},
         "engine": {"core", "eval", "engine"}, "io": {"core", "eval", "io"}}
PUBLIC = {"image.h": "core", "model.h": "core", "evaluate.h": "eval", "analysis.h": "analysis",
          "engine.h": "engine", "lrp.h": "all"}
PUBLIC_DIR = "src/include/lrp"
SUPPORT_DIR = "tests/support"
# Unit tests in src/ may make their models by analysis and evaluate them, whatever their layer.
SRC_TEST_EXTRA = {"src/eval", "src/analysis"}
# Shading-language headers (OSL and the mirrors' shared code): their includes are resolved by
# cmake/assemble_sources.cmake, not by a C++ compiler.
SHADING = {"osl/lrp_eval.h", "mirror/lrp_shared.h"}
CXX = (".h", ".hpp", ".cpp", ".cc")
IMAGE_IO = re.compile(r"^(OpenImageIO|OpenColorIO|OpenEXR|Imath)/")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
ROW = re.compile(r"^\|\s*`([^`]+)/`\s*\|.*\|\s*([^|]*?)\s*\|\s*$")


def parse_allowed(text, known):
    """The column's entries: {folder: None (every file) or a set of file names}, or '*' for
    anything. Unknown names are returned in a list of errors."""
    if text.strip() == "anything":
        return "*", []
    allowed, errors = {}, []
    # Split at commas outside brackets and backticks.
    entries, depth, current = [], 0, ""
    for ch in text:
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        if ch == "," and depth == 0:
            entries.append(current)
            current = ""
        else:
            current += ch
    entries.append(current)
    for entry in entries:
        entry = entry.strip()
        if not entry:
            continue
        m = re.match(r"^([^(]+?)\s*(?:\((.*)\))?$", entry)
        name, note = m.group(1).strip(), (m.group(2) or "")
        if name in ("nothing", "the standard library"):
            continue
        if name == "public API":
            folder = PUBLIC_DIR
        elif name in LAYERS:
            folder = "src/" + name
        elif name in known:
            folder = name
        else:
            errors.append("docs/layout.md: \"%s\" names no folder or layer" % entry)
            continue
        only = None
        if note.startswith("only "):
            only = set(re.findall(r"`([^`]+)`", note))
        allowed[folder] = only
    return allowed, errors


def read_table(root):
    rows = {}
    with open(os.path.join(root, "docs", "layout.md"), encoding="utf-8") as f:
        for line in f:
            m = ROW.match(line)
            if m:
                rows[m.group(1)] = m.group(2)
    return rows


def folder_of(path, folders):
    """The longest folder of the table holding `path`, or None."""
    best = None
    for f in folders:
        if path.startswith(f + "/") and (best is None or len(f) > len(best)):
            best = f
    return best


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "--cached", "--others", "--exclude-standard"], capture_output=True, text=True, check=True).stdout
        return [p for p in out.split("\n") if p]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for dirpath, dirs, names in os.walk(root):
            dirs[:] = [d for d in dirs if not d.startswith((".", "build"))]
            files += [os.path.relpath(os.path.join(dirpath, n), root) for n in names]
        return files


def main(root):
    errors = []
    table = read_table(root)
    folders = sorted(table)
    allowed = {}
    for folder, text in table.items():
        allowed[folder], bad = parse_allowed(text, set(folders))
        errors += bad
    files = [p for p in tracked_files(root) if p.endswith(CXX) and p not in SHADING
             and not p.startswith("tests/consumer/")]  # a separate project, on the installed package
    graph = {}
    for rel in sorted(files):
        folder = folder_of(rel, folders)
        if folder is None:
            errors.append("%s: its folder has no row in docs/layout.md" % rel)
            continue
        name = os.path.basename(rel)
        test = name.endswith("_test.cpp")
        public = folder == PUBLIC_DIR
        layer = rel.split("/")[1] if rel.startswith("src/") and not public else None
        own_layer = PUBLIC.get(name, "unknown") if public else layer
        graph.setdefault(rel, [])
        with open(os.path.join(root, rel), encoding="utf-8") as fh:
            for number, line in enumerate(fh, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                quote, inc = m.groups()
                where = "%s:%d: " % (rel, number)
                if IMAGE_IO.match(inc) and rel.startswith("src/") and layer != "io":
                    errors.append(where + "the %s layer includes image I/O (%s)" % (own_layer, inc))
                    continue
                if quote == "<":
                    if not inc.startswith("lrp/"):
                        continue  # the standard library and third parties
                    target = PUBLIC_DIR + "/" + inc[4:]
                    if not os.path.isfile(os.path.join(root, target)):
                        errors.append(where + "includes <%s>, which is no public header" % inc)
                        continue
                else:
                    target = inc
                    if not os.path.isfile(os.path.join(root, target)):
                        errors.append(where + "includes \"%s\", which names no file from the repository root" % inc)
                        continue
                    if target.startswith(PUBLIC_DIR + "/"):
                        errors.append(where + "includes the public \"%s\" by path; include <lrp/%s>"
                                      % (inc, target[len(PUBLIC_DIR) + 1:]))
                        continue
                graph[rel].append(target)
                to = folder_of(target, folders)
                # The folder's own files, what its row allows, and test support for tests.
                ok = to == folder
                rule = allowed.get(folder, {})
                if not ok and (rule == "*" or (to in rule and (rule[to] is None or name in rule[to]))):
                    ok = True
                if not ok and test and target.startswith(SUPPORT_DIR + "/"):
                    ok = True
                # A layer includes the public headers of its own layer and those below (checked next).
                if not ok and layer and to == PUBLIC_DIR:
                    ok = True
                if not ok and test and rel.startswith("src/") and to in SRC_TEST_EXTRA:
                    ok = True
                if not ok:
                    errors.append(where + "%s/ includes %s (%s/), which its row of docs/layout.md does not allow"
                                  % (folder, inc, to))
                    continue
                # The public headers' own layering.
                if public:
                    target_layer = PUBLIC.get(os.path.basename(target), "unknown")
                    if target_layer == "all":
                        errors.append(where + "includes the umbrella <lrp/lrp.h>; include the layer's header")
                    elif own_layer != "all" and target_layer not in BELOW.get(own_layer, set()):
                        errors.append(where + "the public %s header includes %s (%s), which is not below it"
                                      % (own_layer, inc, target_layer))
                elif layer and to == PUBLIC_DIR and PUBLIC.get(os.path.basename(target)) == "all":
                    errors.append(where + "includes the umbrella <lrp/lrp.h>; include the layer's header")
                elif layer and to == PUBLIC_DIR and not (test and os.path.basename(target) in ("evaluate.h", "analysis.h")):
                    target_layer = PUBLIC.get(os.path.basename(target), "unknown")
                    if target_layer not in BELOW[layer]:
                        errors.append(where + "the %s layer includes %s (%s), which is not below it"
                                      % (layer, inc, target_layer))
    # Include cycles among the project's own files.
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
    print("check_layers: %d files in %d folders, %d violations" % (len(graph), len(folders), len(errors)))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
