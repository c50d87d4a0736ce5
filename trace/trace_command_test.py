# SPDX-License-Identifier: BSD-3-Clause
"""`lrpnoise trace` as a user runs it: stills, turntables, AOVs, frames and --resume, previews
(docs/trace.md).

Run as: /usr/bin/python3 trace_command_test.py LRPNOISE DATA_DIR [unittest args]
(Debian's python3 has numpy and the OpenImageIO bindings.)
"""
import json
import os
import subprocess
import sys
import time
import unittest

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
import command_case  # noqa: E402
import model_cache  # noqa: E402
from command_case import Case, run  # noqa: E402
from image_files import read_channels, read_pixels  # noqa: E402

LRPNOISE = None
DATA = None


class Trace(Case):
    """`lrpnoise trace`: the Embree renderer (docs/trace.md)."""

    def colour_model(self):
        out = self.path("colour.lrp")
        r = model_cache.analysed(LRPNOISE, os.path.join(DATA, "textures/mossy_rock_96.png"), out)
        self.assertTrue(r is None or r.returncode == 0, r and r.stderr)
        return out

    def plane(self, model, out, size, scale, *extra):
        """The built-in plane seen straight down, orthographic, framed exactly: pixel (i, j)
        shows texture position ((i + 0.5) s, (j + 0.5) s) with s = scale / size."""
        r = run("trace", "--model", model, "--shape", "plane", "--projection", "orthographic",
                "--elevation", 90, "--azimuth", 0, "--ortho-height", 2, "--size", f"{size}x{size}",
                "--spp", 1, "--texture-scale", scale, "-o", out, *extra)
        self.assertEqual(r.returncode, 0, r.stderr)
        return read_channels(out)[0]

    def test_plane_albedo_equals_render(self):
        # The front-facing plane's albedo, unfiltered, is `render` of the same texture region:
        # within 1e-5 of the texture's standard deviation against the reference engine (clamped
        # to [0, 1] as the albedo is); against the fast engine within the fast engine's own
        # contract with the reference, 1e-4 (its polynomial phasors, through the value table's
        # slope, reach 1.3e-5 on brick).
        for model in (self.model(), self.colour_model()):
            c = self.plane(model, self.path("plane.exr"), 64, 40, "--filter", "none", "--aov", "albedo")
            albedo = np.stack([c["albedo.R"], c["albedo.G"], c["albedo.B"]], -1)
            self.assertTrue((c["A"] == 1).all())
            for engine in ("fast", "reference"):
                r = run("render", model, "-o", self.path("ref.exr"), "--size", "64x64", "--scale", 0.625,
                        "--filter", "none", "--engine", engine)
                self.assertEqual(r.returncode, 0, r.stderr)
                ref, _ = read_pixels(self.path("ref.exr"))
                ref = ref[:, :, :3] if ref.shape[2] >= 3 else np.repeat(ref[:, :, :1], 3, -1)
                sigma = ref.std()
                err = np.abs(albedo - np.clip(ref, 0, 1)).max() / sigma
                print(f"[trace] plane albedo against render --engine {engine}: max {err:.3g} sigma", file=sys.stderr)
                self.assertLessEqual(err, 1e-5 if engine == "reference" else 1e-4)
                self.assertLess(((ref <= 0) | (ref >= 1)).mean(), 0.05)  # few values clamped

    def test_frame_names_of_any_length(self):
        # 40 '#': each frame its own file, zero-padded to the run (a 32-byte buffer once sent
        # every frame to one file).
        pattern = self.path("f" + "#" * 40 + ".exr")
        r = run("trace", "--model", self.model(), "--shape", "plane", "--turntable", 2, "--size", "8x8", "--spp", 1,
                "-o", pattern)
        self.assertEqual(r.returncode, 0, r.stderr)
        for f in (1, 2):
            self.assertTrue(os.path.isfile(self.path("f" + str(f).zfill(40) + ".exr")), f)

    def test_uvs_over_udim_tiles_read_the_tiles_texels(self):
        # A mesh whose UVs span tiles 1001 and 1002 (u in [0, 2]), traced at --texture-scale
        # N (the texels per UV unit of render --udim ... --texels N at scale 1: docs/udim.md),
        # shows each tile's texels: pixel (i, j) of a 2N x N orthographic view is UV
        # ((i + 0.5) / N, 1 - (j + 0.5) / N), texel (i mod N, j) of tile 1001 + i div N.
        n = 32
        obj = self.path("two_tiles.obj")
        with open(obj, "w") as f:
            f.write("v -2 0 1\nv 2 0 1\nv 2 0 -1\nv -2 0 -1\nvt 0 0\nvt 2 0\nvt 2 1\nvt 0 1\n"
                    "vn 0 1 0\nf 1/1/1 2/2/1 3/3/1 4/4/1\n")
        model = self.colour_model()
        out = self.path("tiles_traced.exr")
        r = run("trace", "--model", model, obj, "--mapping", "uv", "--projection", "orthographic",
                "--elevation", 90, "--azimuth", 0, "--ortho-height", 2, "--size", f"{2 * n}x{n}", "--spp", 1,
                "--texture-scale", n, "--filter", "none", "--aov", "albedo,uv", "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        c = read_channels(out)[0]
        self.assertTrue((c["A"] == 1).all())
        self.assertLess(np.abs(c["uv.U"][0, [0, n, 2 * n - 1]] - np.array([0.5, n + 0.5, 2 * n - 0.5]) / n).max(), 1e-5)
        albedo = np.stack([c["albedo.R"], c["albedo.G"], c["albedo.B"]], -1)
        r = run("render", model, "--udim", "1001,1002", "--texels", n, "--filter", "none", "--engine", "reference",
                "-o", self.path("set.<UDIM>.exr"))
        self.assertEqual(r.returncode, 0, r.stderr)
        tiles = [read_pixels(self.path("set.%d.exr" % t))[0][:, :, :3] for t in (1001, 1002)]
        ref = np.concatenate(tiles, axis=1)
        err = np.abs(albedo - np.clip(ref, 0, 1)).max() / ref.std()
        print(f"[trace] UVs over tiles 1001|1002 against render --udim: max {err:.3g} sigma", file=sys.stderr)
        self.assertLessEqual(err, 1e-5)

    def test_bump_normal_follows_the_height(self):
        # The normal AOV against central differences of the height AOV (no finite differences in
        # the renderer: the analytic gradient), on the plane at 1/16 texture unit per pixel.
        bump, size, scale = 0.5, 96, 6.0
        c = self.plane(self.colour_model(), self.path("bump.exr"), size, scale, "--filter", "none", "--bump", bump,
                       "--aov", "height,normal")
        h = c["height"].astype(np.float64)
        n = np.stack([c["N.X"], c["N.Y"], c["N.Z"]], -1)
        s = scale / size
        # Fourth-order central differences: the second-order ones' own truncation error is of
        # the size of the bound on a rough example (1.1e-2 on this one, falling as s^2 with
        # finer pixels while the fourth-order one falls to 3e-3, 1e-3, 4e-4 at s, s/2, s/4).
        hx = (-h[2:-2, 4:] + 8 * h[2:-2, 3:-1] - 8 * h[2:-2, 1:-3] + h[2:-2, :-4]) / (12 * s)
        hy = (-h[4:, 2:-2] + 8 * h[3:-1, 2:-2] - 8 * h[1:-3, 2:-2] + h[:-4, 2:-2]) / (12 * s)
        # The plane's normal +Y; texture x along +X, texture y (down the image) along +Z.
        m = np.stack([-bump * hx, np.ones_like(hx), -bump * hy], -1)
        m /= np.linalg.norm(m, axis=-1, keepdims=True)
        d = np.abs(m - n[2:-2, 2:-2])
        tilt = np.degrees(np.arccos(np.clip(n[:, :, 1], -1, 1))).mean()
        print(f"[trace] bump normal against central differences: max {d.max():.3g}, RMS "
              f"{np.sqrt((d ** 2).mean()):.3g}, mean tilt {tilt:.1f} deg", file=sys.stderr)
        self.assertGreater(tilt, 3.0)  # the bump is there
        self.assertLess(d.max(), 1e-2)
        # Without --bump the normal is the plane's.
        c = self.plane(self.model(), self.path("flat.exr"), 32, scale, "--aov", "normal")
        self.assertLess(np.abs(c["N.Y"] - 1).max(), 1e-6)

    def test_filtering_removes_aliasing(self):
        # The sphere with its texture 16 times denser (each pixel covers about 16 x 16 texels at
        # the centre): 1 spp filtered by the ray differentials against 256 spp point samples,
        # the ground truth of the pixel's average; 1 spp unfiltered for scale.
        model = self.colour_model()
        common = ["--size", "64x64", "--texture-scale", 16 * 2 * 96, "--aov", "albedo", "--light-angle", 0]

        def albedo(out, *extra):
            r = run("trace", "--model", model, "-o", self.path(out), *common, *extra)
            self.assertEqual(r.returncode, 0, r.stderr)
            c = read_channels(self.path(out))[0]
            return np.stack([c["albedo.R"], c["albedo.G"], c["albedo.B"]], -1), c["A"]

        truth, a0 = albedo("truth.exr", "--spp", 256, "--filter", "none")
        filtered, a1 = albedo("filtered.exr", "--spp", 1)
        aliased, a2 = albedo("aliased.exr", "--spp", 1, "--filter", "none")
        inside = (a0 == 1) & (a1 == 1) & (a2 == 1)
        rms_f = np.sqrt(((filtered - truth)[inside] ** 2).mean())
        rms_a = np.sqrt(((aliased - truth)[inside] ** 2).mean())
        spread = truth[inside].std()
        print(f"[trace] aliasing, RMS against 256 spp: filtered {rms_f:.4g}, unfiltered {rms_a:.4g} "
              f"(the truth's own spread {spread:.4g}, {inside.sum()} pixels)", file=sys.stderr)
        self.assertLess(rms_f, 0.35 * rms_a)

    def test_frames_split_bit_for_bit_and_resume(self):
        model = self.model()
        common = ["--model", model, "--size", "40x32", "--spp", 2, "--turntable", 8, "--bump", 1,
                  "--aov", "albedo,normal,depth,uv,height"]
        r = run("trace", *common, "--threads", 2, "-o", self.path("full.####.exr"))
        self.assertEqual(r.returncode, 0, r.stderr)
        frames = sorted(f for f in os.listdir(self.dir) if f.startswith("full."))
        self.assertEqual(frames, [f"full.{i:04d}.exr" for i in range(1, 9)])
        first = read_pixels(self.path("full.0001.exr"))[0]
        self.assertFalse(np.array_equal(first, read_pixels(self.path("full.0002.exr"))[0]))  # it turns
        for threads in (1, 2):
            r = run("trace", *common, "--threads", threads, "--frames", "3-4", "-o", self.path(f"part{threads}.##.exr"))
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(sorted(f for f in os.listdir(self.dir) if f.startswith(f"part{threads}.")),
                             [f"part{threads}.03.exr", f"part{threads}.04.exr"])
            for f in (3, 4):
                a = read_pixels(self.path(f"full.{f:04d}.exr"))[0]
                b = read_pixels(self.path(f"part{threads}.{f:02d}.exr"))[0]
                self.assertTrue(np.array_equal(a, b), f"frame {f}, {threads} threads")
        # --resume: complete frames are left alone; a missing one, one cut in its header and one
        # cut in half (its header whole: it used to be kept, half its pixels wrong) are rendered
        # again, to the same bytes (no wall-clock attribute in a frame).
        mtimes = {f: os.stat(self.path(f)).st_mtime_ns for f in frames}
        data = {}
        for f in frames:
            with open(self.path(f), "rb") as fh:
                data[f] = fh.read()
        redone = ("full.0005.exr", "full.0006.exr", "full.0007.exr")
        os.remove(self.path("full.0005.exr"))
        with open(self.path("full.0006.exr"), "r+b") as f:
            f.truncate(100)
        with open(self.path("full.0007.exr"), "r+b") as f:
            f.truncate(len(data["full.0007.exr"]) // 2)
        r = run("trace", *common, "--resume", "-o", self.path("full.####.exr"))
        self.assertEqual(r.returncode, 0, r.stderr)
        for f in frames:
            changed = os.stat(self.path(f)).st_mtime_ns != mtimes[f]
            self.assertEqual(changed, f in redone, f)
            with open(self.path(f), "rb") as fh:
                self.assertEqual(fh.read(), data[f], f)
        # A different render (another spp) is not "complete" for --resume.
        before = os.stat(self.path("full.0001.exr")).st_mtime_ns
        r = run("trace", *common[:4], "--spp", 1, *common[6:], "--resume", "--frames", 1,
                "-o", self.path("full.####.exr"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertNotEqual(os.stat(self.path("full.0001.exr")).st_mtime_ns, before)

    def test_same_inputs_same_bytes(self):
        # trace's and render's files hold no wall-clock time (OpenImageIO's DateTime): two runs a
        # second apart give the same bytes.
        model = self.model()
        outputs = []
        for k in (1, 2):
            r = run("trace", "--model", model, "--size", "24x16", "--spp", 1, "-o", self.path(f"t{k}.exr"))
            self.assertEqual(r.returncode, 0, r.stderr)
            r = run("render", model, "--size", "24x16", "-o", self.path(f"r{k}.exr"))
            self.assertEqual(r.returncode, 0, r.stderr)
            outputs.append([open(self.path(f"{c}{k}.exr"), "rb").read() for c in "tr"])
            time.sleep(1.1)
        self.assertEqual(outputs[0], outputs[1])
        self.assertEqual(oiio.ImageInput.open(self.path("t1.exr")).spec().getattribute("DateTime"), None)

    def test_memory_does_not_grow_with_the_frame(self):
        # Frames are streamed a row of EXR tiles at a time (with every AOV, a 4096^2 frame took
        # 1.1 GB before, 0.2 GB after): 2048^2 needs no more than 256^2 but a few bands.
        model = self.model()
        peaks = {}
        for side in (256, 2048):
            proc = subprocess.Popen([LRPNOISE, "trace", "--model", model, "--size", f"{side}x{side}", "--spp", "1",
                                     "--aov", "albedo,normal,depth,uv,height", "--preview", self.path("p.png"),
                                     "-o", self.path("big.exr")], stdin=subprocess.DEVNULL,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            _, status, usage = os.wait4(proc.pid, 0)
            self.assertEqual(status, 0, proc.stderr.read())
            peaks[side] = usage.ru_maxrss / 1024
        print(f"[trace] peak resident size: {peaks[256]:.0f} MB at 256^2, {peaks[2048]:.0f} MB at 2048^2 "
              "(every AOV and a preview)", file=sys.stderr)
        # The whole 2048^2 frame would be 235 MB of floats and 12 MB of preview.
        self.assertLess(peaks[2048] - peaks[256], 40)
        self.assertEqual(read_channels(self.path("big.exr"))[0]["A"].shape, (2048, 2048))

    def test_frames_that_are_one_file_are_refused(self):
        # A symbolic link from frame 2's path onto frame 1's: --resume used to write frame 2
        # through it, onto frame 1.
        model = self.model()
        common = ["--model", model, "--size", "24x16", "--spp", 1, "--turntable", 3]
        r = run("trace", *common, "-o", self.path("tt.####.exr"))
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(self.path("tt.0001.exr"), "rb") as f:
            first = f.read()
        os.remove(self.path("tt.0002.exr"))
        os.symlink("tt.0001.exr", self.path("tt.0002.exr"))
        for extra in (["--resume"], []):
            r = run("trace", *common, *extra, "-o", self.path("tt.####.exr"))
            self.assertFails(r, "tt.0002.exr", "tt.0001.exr", "are one file")
            with open(self.path("tt.0001.exr"), "rb") as f:
                self.assertEqual(f.read(), first)
        # A preview without #### (each frame would replace the last).
        r = run("trace", *common, "-o", self.path("u.####.exr"), "--preview", self.path("p.png"))
        self.assertFails(r, "--preview", "####")

    def test_resume_renders_again_after_the_mesh_changes(self):
        model = self.model()
        obj = self.path("quad.obj")
        quad = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n"
        with open(obj, "w") as f:
            f.write(quad)
        common = ["--model", model, obj, "--size", "24x16", "--spp", 1, "--turntable", 2, "--resume",
                  "-o", self.path("q.####.exr")]
        r = run("trace", *common)
        self.assertEqual(r.returncode, 0, r.stderr)
        stamp = lambda: [os.stat(self.path(f"q.000{k}.exr")).st_mtime_ns for k in (1, 2)]  # noqa: E731
        before = stamp()
        # A comment changes nothing read: the frames are kept.
        with open(obj, "w") as f:
            f.write("# exported again\n" + quad)
        r = run("trace", *common)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(stamp(), before)
        # One vertex moved: the same path and triangle count, but not the same mesh.
        with open(obj, "w") as f:
            f.write(quad.replace("v 1 1 0", "v 1.2 1 0"))
        r = run("trace", *common)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(all(a != b for a, b in zip(stamp(), before)))

    def test_still_with_no_mesh_file_and_its_header(self):
        pre = self.path("still.png")
        r = run("trace", "--model", self.colour_model(), "-o", self.path("still.exr"), "--size", "48x32",
                "--spp", 2, "--bump", 1, "--aov", "depth,uv", "--preview", pre, "--stats")
        self.assertEqual(r.returncode, 0, r.stderr)
        stats = json.loads(r.stdout.strip().splitlines()[-1])
        self.assertEqual(stats["camera_rays"], 48 * 32 * 2)
        self.assertGreater(stats["texture_points"], 0)
        c, spec = read_channels(self.path("still.exr"))
        self.assertEqual(sorted(c), sorted(["R", "G", "B", "A", "Z", "uv.U", "uv.V"]))
        self.assertEqual(spec.tile_width, 64)
        self.assertEqual(spec.get_string_attribute("compression"), "zip")
        self.assertEqual(spec.get_int_attribute("lrp:frame"), 1)
        hit = c["A"] > 0
        self.assertGreater(hit.mean(), 0.1)
        self.assertTrue((c["R"][~hit] == 0).all())
        self.assertGreater(c["R"][hit].mean(), 0.01)  # lit
        self.assertTrue(((c["uv.U"][hit] >= 0) & (c["uv.U"][hit] <= 1)).all())
        self.assertTrue((c["Z"][hit] > 0).all())
        self.assertTrue(os.path.exists(pre))

    def test_triplanar_needs_no_uvs(self):
        obj = self.path("cube.obj")
        with open(obj, "w") as f:
            f.write("v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
                    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 4 8 7\nf 4 7 3\n"
                    "f 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n")
        out = self.path("cube.exr")
        r = run("trace", "--model", self.model(), obj, "-o", out, "--size", "32x32", "--spp", 1)
        self.assertFails(r, "has no UVs", "--mapping triplanar", output=out)
        for mapping in ("triplanar", "object"):
            r = run("trace", "--model", self.model(), obj, "-o", out, "--size", "32x32", "--spp", 1,
                    "--mapping", mapping, "--bump", 1)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertGreater(read_channels(out)[0]["A"].mean(), 0.2)

    def test_bad_meshes(self):
        out = self.path("o.exr")
        model = self.model()
        r = run("trace", "--model", model, self.path("missing.obj"), "-o", out)
        self.assertFails(r, "missing.obj", output=out)
        for name, data in (("empty.obj", b""), ("noise.obj", bytes(range(256)) * 40), ("lines.obj", b"v 0 0 0\nv 1 0 0\nl 1 2\n"),
                           ("noise.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")):
            with open(self.path(name), "wb") as f:
                f.write(data)
            r = run("trace", "--model", model, self.path(name), "-o", out, "--mapping", "triplanar")
            self.assertFails(r, name, output=out)
        # A file that crashes assimp's Collada reader (a non-numeric array count): an error
        # naming it, from the reader's child process; this process goes on.
        dae = self.path("crash.dae")
        with open(dae, "w") as f:
            f.write('<?xml version="1.0"?>\n<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" '
                    'version="1.4.1"><library_geometries><geometry id="t"><mesh><source id="p">'
                    '<float_array id="pa" count="x">0 0 0 1 0 0 0 1 0</float_array><technique_common>'
                    '<accessor source="#pa" count="3" stride="3"><param name="X" type="float"/>'
                    '<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common>'
                    '</source><vertices id="v"><input semantic="POSITION" source="#p"/></vertices>'
                    '<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p>'
                    '</triangles></mesh></geometry></library_geometries><library_visual_scenes>'
                    '<visual_scene id="s"><node id="n"><instance_geometry url="#t"/></node></visual_scene>'
                    '</library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>\n')
        r = run("trace", "--model", model, dae, "-o", out, "--mapping", "triplanar", "--size", "8x8", "--spp", 1)
        self.assertFails(r, "crash.dae", "crashed", output=out)
        with open(dae) as f:
            good = f.read().replace('count="x"', 'count="9"')
        with open(dae, "w") as f:
            f.write(good)
        r = run("trace", "--model", model, dae, "-o", out, "--mapping", "triplanar", "--size", "8x8", "--spp", 1)
        self.assertEqual(r.returncode, 0, r.stderr)
        # Degenerate triangles and NaN vertices: skipped and counted, the rest rendered.
        obj = self.path("bad.obj")
        with open(obj, "w") as f:
            f.write("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv nan 0 0\nv 2 2 0\n"
                    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0 0\nvt 1 1\n"
                    "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 1/1 5/5 2/2\nf 1/1 3/3 6/6\nf 2/2 2/2 3/3\n")
        r = run("trace", "--model", model, obj, "-o", out, "--size", "24x24", "--spp", 1, "--elevation", 0,
                "--azimuth", 0)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("skipped 1 triangles with a NaN or infinite vertex and 2 degenerate", r.stderr)
        self.assertGreater(read_channels(out)[0]["A"].mean(), 0.2)

    def test_bad_arguments(self):
        model = self.model()
        out = self.path("o.exr")
        cases = [
            (["--turntable", 8, "--frames", "9-10", "-o", self.path("t.####.exr")], ["--frames", "1-8"]),
            (["--turntable", 8, "--frames", "3-x", "-o", self.path("t.####.exr")], ["--frames"]),
            (["--turntable", 8, "-o", out], ["####"]),
            (["--frames", 2, "-o", out], ["--frames", "1-1"]),
            (["--shape", "cone", "-o", out], ["--shape", "cone"]),
            (["--mapping", "cylinder", "-o", out], ["--mapping"]),
            (["--aov", "albedo,motion", "-o", out], ["--aov", "motion"]),
            (["--size", "0x10", "-o", out], ["--size"]),
            (["-o", self.path("no/such/dir/o.exr")], ["no/such/dir"]),
            (["-o", self.dir], [self.dir]),
            (["--out-colorspace", "nope", "-o", out], ["nope"]),
            (["--turntable", 2, "-o", self.path("f####.png")], ["f####.png", ".exr"]),
        ]
        usage = 8  # the first ones are usage errors: exit status 2 (docs/cli.md)
        for k, (args, words) in enumerate(cases):
            r = run("trace", "--model", model, "--spp", 1, "--size", "8x8", *args)
            self.assertFails(r, *words, output=out)
            if k < usage or k == len(cases) - 1:
                self.assertEqual(r.returncode, 2, args)
        self.assertFalse(os.path.exists(self.path("f0001.png")))
        r = run("trace", "--model", self.path("none.lrp"), "-o", out)
        self.assertFails(r, "none.lrp", output=out)
        r = run("trace", "--model", model, "--spp", 0, "-o", out)
        self.assertNotEqual(r.returncode, 0)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    LRPNOISE, DATA = command_case.configure(sys.argv)
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
