#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Holds the shading-language mirrors to their C++ (docs/changing-the-method.md; the test
`mirror.counterparts`). Fails, naming the file and line, when:
  - a function of a mirror source (glsl/lrp.glsl, osl/lrp_eval.h, mirror/lrp_shared.h) carries
    neither a "mirrors: NAME (FILE)" line naming a C++ function that FILE under src/ still
    defines, nor a "shader-only:" line saying why it has no counterpart;
  - a mirror source #defines a name the generated constants define (a constant retyped), or
    holds the value of a generated constant as a literal (hash multipliers, stream tags and
    polynomial coefficients: numbers that only the C++ may spell);
  - a generated constant is not used by any mirror source (the table and the mirrors drifted).
Usage: check_mirrors.py REPO_ROOT GENERATED_CONSTANTS_H
       check_mirrors.py REPO_ROOT --run LRP_MIRROR_CONSTANTS   (writes the header first)"""
import re
import subprocess
import sys
import tempfile
from pathlib import Path

SOURCES = ["mirror/lrp_shared.h", "glsl/lrp.glsl", "glsl/lrp_render.comp", "osl/lrp_eval.h", "osl/lrpnoise.osl.in"]
FUNCTION = re.compile(r"^(?:void|float|int|uint|bool|vec[234]|color|point|vector|LRP_UINT)\s+(lrp_\w+)\s*\(")
MIRRORS = re.compile(r"mirrors:\s*(\w+)\s*\(([\w/.]+\.(?:h|cpp))")


def comment_above(lines, i):
    """The comment block right above line i (the function's documentation)."""
    block = []
    j = i - 1
    while j >= 0 and lines[j].lstrip().startswith("//"):
        block.insert(0, lines[j])
        j -= 1
    return " ".join(l.strip().lstrip("/").strip() for l in block)


def defines(text, name):
    """Whether C++ source `text` defines function `name` (a declaration or definition with a body)."""
    return re.search(r"[\w&*>]\s+" + re.escape(name) + r"\s*\([^;{]*\)\s*(?:const\s*)?\{", text, re.S) is not None


def main():
    if len(sys.argv) == 4 and sys.argv[2] == "--run":
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "lrp_constants.h"
            subprocess.run([sys.argv[3], str(out)], check=True)
            return check(Path(sys.argv[1]), out)
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    return check(Path(sys.argv[1]), Path(sys.argv[2]))


def check(root, generated):
    problems = []
    constants = {}
    for line in generated.read_text().splitlines():
        m = re.match(r"#define (LRP_\w+) (\S+)", line)
        if m:
            constants.setdefault(m.group(1), []).append(m.group(2))
    if len(constants) < 20:
        problems.append(f"{generated}: only {len(constants)} constants: not the generated header?")
    # Literals only the C++ may spell: integers above 255 (hex and signed decimal) and the floats
    # with 6 or more significant digits (their first 6 digits).
    literals = set()
    for values in constants.values():
        for v in values:
            v = v.strip("()")
            if re.fullmatch(r"0x[0-9a-f]+u", v):
                n = int(v[:-1], 16)
                if n > 255:
                    for lit in (v[:-1], str(n), str(n - (1 << 32) if n >= 1 << 31 else n)):
                        literals.add((lit, re.escape(lit.lstrip("-")) + r"[uU]?(?!\w)"))
            elif re.fullmatch(r"-?\d+", v):
                if abs(int(v)) > 255:
                    literals.add((v, re.escape(v.lstrip("-")) + r"[uU]?(?!\w)"))
            else:
                digits = re.sub(r"[^0-9]", "", v.split("e")[0]).lstrip("0")
                if len(digits) >= 6 and "." in v:
                    prefix = v.lstrip("-")[: v.lstrip("-").find(".") + 5]
                    literals.add((v, re.escape(prefix) + r"\d*"))
    used = set()
    sources = {}
    for rel in SOURCES:
        path = root / rel
        sources[rel] = path.read_text()
    cpp = {}
    for rel, text in sources.items():
        lines = text.splitlines()
        for i, line in enumerate(lines):
            where = f"{rel}:{i + 1}"
            code = line.split("//")[0]
            for name in re.findall(r"\bLRP_\w+", code):
                used.add(name)
            m = re.match(r"\s*#define\s+(LRP_\w+)", code)
            if m and m.group(1) in constants:
                problems.append(f"{where}: #defines {m.group(1)}, a generated constant (lrp_constants.h)")
            for lit, pattern in literals:
                if re.search(r"(?<![\w.])" + pattern, code):
                    problems.append(f"{where}: the literal {lit} is a generated constant's value: use its name")
            f = FUNCTION.match(line)
            if not f:
                continue
            doc = comment_above(lines, i)
            tags = MIRRORS.findall(doc)
            if not tags:
                if "shader-only:" not in doc:
                    problems.append(f"{where}: {f.group(1)} names no C++ counterpart (\"mirrors: NAME (FILE)\") "
                                    "and is not marked \"shader-only:\"")
                continue
            for name, file in tags[:1]:
                source = root / "src" / file
                if not source.exists():
                    problems.append(f"{where}: {f.group(1)} mirrors {name} in src/{file}, which does not exist")
                    continue
                text_cpp = cpp.setdefault(file, source.read_text())
                if not defines(text_cpp, name):
                    problems.append(f"{where}: {f.group(1)} mirrors {name}, which src/{file} no longer defines")
    for name in sorted(constants):
        if name not in used:
            problems.append(f"{generated}: {name} is generated but no mirror source uses it")
    for p in problems:
        print(p)
    print(f"check_mirrors: {len(problems)} problem(s) in {len(SOURCES)} mirror sources, {len(constants)} generated constants")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
