# SPDX-License-Identifier: BSD-3-Clause
"""Speed of exported shaders in Cycles (docs/osl.md, "Speed"): a benchmark, not a test.

Run as: BPY_PYTHON tools/osl_bench.py LRPNOISE MODEL.lrp [MODEL.lrp ...] [--size 1024] [--threads 2]

Each scene is an orthographic camera over a plane, one sample per pixel, an Emission shader fed
by the texture, OSL shading on the CPU; the same set-up with Blender's Gabor Texture node (2D)
and Noise Texture node, and with a constant colour (the cost of the rest of the render). Each is
rendered once to compile the shader group, then the fastest of three renders is taken. It also times
Cycles' compile of each exported shader (OSL's oslc, in-process) and the JIT of its shader group
(the first render's time beyond the others').
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
import cycles_scene  # noqa: E402  (bpy and the wheel's bundled site-packages)
from cycles_scene import _cycles, bpy  # noqa: E402


def scene(size, threads, out):
    return cycles_scene.plane_scene(size, 256, threads, out)  # 256 texture units across


FIRST = []  # seconds of each first render: the shader group's JIT compile, and a render


def timed_render(repeats=3):
    start = time.time()
    bpy.ops.render.render(write_still=False)  # compiles and warms up
    FIRST.append(time.time() - start)
    best = float("inf")
    for _ in range(repeats):  # the fastest of a few: the least disturbed by the rest of the machine
        start = time.time()
        bpy.ops.render.render(write_still=False)
        best = min(best, time.time() - start)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("lrpnoise")
    ap.add_argument("models", nargs="+")
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--filter", type=int, nargs="+", default=[1, 0], help="Filter values to time (1, 0 or both)")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="lrp_osl_bench_")
    out = os.path.join(tmp, "o.exr")
    rows = []

    nt, emission = scene(a.size, a.threads, out)
    base = timed_render()
    rows.append(("constant colour (the rest of the render)", base, None))

    nt, emission = scene(a.size, a.threads, out)
    coords = nt.nodes.new("ShaderNodeTexCoord")
    gabor = nt.nodes.new("ShaderNodeTexGabor")
    gabor.gabor_type = "2D"
    gabor.inputs["Scale"].default_value = 0.05
    nt.links.new(coords.outputs["Object"], gabor.inputs["Vector"])
    nt.links.new(gabor.outputs["Value"], emission.inputs["Color"])
    rows.append(("Gabor Texture node (2D, defaults)", timed_render(), None))

    nt, emission = scene(a.size, a.threads, out)
    coords = nt.nodes.new("ShaderNodeTexCoord")
    noise = nt.nodes.new("ShaderNodeTexNoise")
    noise.noise_dimensions = "2D"
    nt.links.new(coords.outputs["Object"], noise.inputs["Vector"])
    nt.links.new(noise.outputs["Color"], emission.inputs["Color"])
    rows.append(("Noise Texture node (2D, defaults)", timed_render(), None))

    for model in a.models:
        if model.endswith(".osl"):  # a shader as it is (to time an edit of one)
            osl = os.path.join(tmp, os.path.basename(model))
            with open(model) as f, open(osl, "w") as g:
                g.write(f.read())
            r = subprocess.CompletedProcess([], 0, "x, %.1f KB of source, y" % (os.path.getsize(osl) / 1024.0), "")
        else:
            osl = os.path.join(tmp, os.path.splitext(os.path.basename(model))[0] + ".osl")
            r = subprocess.run([a.lrpnoise, "export-osl", model, "-o", osl], capture_output=True, text=True)
            if r.returncode:
                sys.exit(r.stderr)
        start = time.time()
        if not _cycles.osl_compile(osl, osl[:-4] + ".oso"):
            sys.exit("compile failed: " + osl)
        compile_s = time.time() - start
        for filtered in a.filter:
            nt, emission = scene(a.size, a.threads, out)
            coords = nt.nodes.new("ShaderNodeTexCoord")
            script = cycles_scene.script_node(nt, osl)
            script.inputs["Filter"].default_value = filtered
            nt.links.new(coords.outputs["Object"], script.inputs["Vector"])
            nt.links.new(script.outputs["Color"], emission.inputs["Color"])
            label = "%s (%s, %s)" % (os.path.basename(model), r.stdout.split(", ")[1].strip(),
                                     "filtered" if filtered else "unfiltered")
            best = timed_render()
            rows.append((label, best, "%.3f / %.2f" % (compile_s, FIRST[-1] - best)))

    print("\nCycles CPU, %d threads, %d x %d, 1 sample per pixel, one plane, Emission" % (a.threads, a.size, a.size))
    print("%-62s %9s %9s %10s %16s" % ("texture", "render s", "- base s", "Mpix/s", "oslc / JIT s"))
    for label, seconds, compile_s in rows:
        net = seconds - base
        mpix = a.size * a.size / net / 1e6 if net > 0 else float("inf")
        print("%-62s %9.3f %9.3f %10.2f %16s" % (label, seconds, net, mpix, compile_s or ""))


if __name__ == "__main__":
    main()
