# SPDX-License-Identifier: BSD-3-Clause
"""lrpnoise.farm (docs/farm.md): OpenCue jobs serialised offline by pyoutline, checked against
what OpenCue's job-spec DTD (cjsl-1.15) requires, and run task by task here as Cuebot would
dispatch them (its frame tokens substituted). The frames must equal a one-machine run bit for
bit, also after a task is killed and retried.

Run by a Python with pyoutline (tools/quickstart.sh makes <build>/farm-venv), with PYTHONPATH
holding the build tree's package and LRPNOISE, LRP_REF set (python/CMakeLists.txt).
"""
import os
import re
import shlex
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import xml.etree.ElementTree as ET

import numpy as np
import OpenImageIO as oiio

import lrpnoise.farm as farm

LRPNOISE = os.environ["LRPNOISE"]
MODEL = os.path.join(os.environ["LRP_REF"], "colour_hist_auto.lrp")
OIIOTOOL = "oiiotool"

# What cjsl-1.15 requires of the elements a job holds, as regular expressions over an element's
# child tags in order (read from the DTD in OpenCue's repository: the required children, their
# order and the optional ones between them), and its required attributes with their allowed values.
CONTENT = {
    "spec": r"(facility )?(dept )?show shot user (email )?(uid )?(job )*(depends )*",
    "job": r"(paused )?(priority )?(maxretries )?(maxcores )?(maxgpus )?(autoeat )?(localbook )?(os )?(env )*(layers )?",
    "layers": r"(layer )+",
    "layer": r"cmd range chunk (cores )?(threadable )?(memory )?(gpus )?(gpu )?(gpu_memory )?(timeout )?"
             r"(timeout_llu )?(tags )?(limits )?(env )*(services )?(outputs )*",
    "services": r"(service )+",
    "env": r"(key )*",
    "outputs": r"(output )*",
    "depends": r"(depend )*",
    "depend": r"depjob (deplayer )?(depframe )?onjob (onlayer )?(onframe )?",
}
NMTOKEN = r"[A-Za-z0-9._:-]+"
ATTRIBUTES = {
    "job": {"name": NMTOKEN},
    "layer": {"name": NMTOKEN, "type": r"Render|Util|Post"},
    "key": {"name": NMTOKEN},
    "depend": {"type": r"LAYER_ON_SIM_FRAME|PREVIOUS_FRAME|JOB_ON_JOB|JOB_ON_LAYER|JOB_ON_FRAME|LAYER_ON_JOB|"
                       r"LAYER_ON_FRAME|LAYER_ON_LAYER|FRAME_ON_JOB|FRAME_ON_LAYER|FRAME_ON_FRAME|FRAME_BY_FRAME"},
}


def check_spec(test, xml):
    """The job spec's doctype and every element's children and attributes against CONTENT and
    ATTRIBUTES."""
    test.assertRegex(xml, r'<!DOCTYPE spec PUBLIC "[^"]*" "[^"]*/cjsl-1\.15\.dtd">')
    root = ET.fromstring(xml)
    test.assertEqual(root.tag, "spec")
    for e in root.iter():
        if e.tag in CONTENT:
            children = "".join(c.tag + " " for c in e)
            test.assertRegex(children, "^(?:%s)$" % CONTENT[e.tag], "<%s> holds %s" % (e.tag, children))
        for name, allowed in ATTRIBUTES.get(e.tag, {}).items():
            test.assertIn(name, e.attrib, "<%s> without %s" % (e.tag, name))
            test.assertRegex(e.attrib[name], "^(?:%s)$" % allowed)
    return root


def frames_of(spec):
    """The frames of a range as we write them ("1-4", "1001-1003,1011")."""
    out = []
    for part in spec.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def dispatch(layer, job):
    """The tasks of a <layer> as Cuebot cuts and dispatches them: its frames in chunks, each
    command with the dispatch tokens of its chunk substituted. Returns [(frames, command)]."""
    frames, chunk = frames_of(layer.findtext("range")), int(layer.findtext("chunk"))
    tasks = []
    for i in range(0, len(frames), chunk):
        c = frames[i:i + chunk]
        cmd = layer.findtext("cmd")
        for token, value in (("#ZFRAME#", "%04d" % c[0]), ("#IFRAME#", str(c[0])), ("#FRAME_START#", str(c[0])),
                             ("#FRAME_END#", str(c[-1])), ("#FRAME_CHUNK#", str(chunk)),
                             ("#LAYER#", layer.get("name")), ("#JOB#", job),
                             ("#FRAME#", "%04d-%s" % (c[0], layer.get("name")))):
            cmd = cmd.replace(token, value)
        tasks.append((c, cmd))
    return tasks


def run_task(cmd):
    # A host runs a task's command through the shell.
    return subprocess.run(["/bin/sh", "-c", cmd], capture_output=True, text=True, timeout=600,
                          stdin=subprocess.DEVNULL)


def pixels(path):
    inp = oiio.ImageInput.open(path)
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    px = np.asarray(inp.read_image(oiio.FLOAT))
    attrs = {a.name: a.value for a in spec.extra_attribs if a.name.startswith("lrp:")}
    inp.close()
    return px, attrs


def farm_command(*args):
    return subprocess.run([sys.executable, "-m", "lrpnoise.farm", *args], capture_output=True, text=True,
                          timeout=120, stdin=subprocess.DEVNULL)


class Turntable(unittest.TestCase):
    FRAMES = 4

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="lrp_farm_")
        cls.dir = cls.tmp.name
        cls.trace = ["trace", "--model", MODEL, "--shape", "sphere", "--turntable", str(cls.FRAMES), "--size",
                     "96x64", "--spp", "4"]
        # One machine: the whole turntable in one run.
        os.makedirs(os.path.join(cls.dir, "one"))
        r = subprocess.run([LRPNOISE, *cls.trace, "-o", os.path.join(cls.dir, "one", "tt.####.exr")],
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        cls.job = os.path.join(cls.dir, "job.xml")
        cls.out = os.path.join(cls.dir, "farm dir", "tt.####.exr")  # a space: commands are quoted
        os.makedirs(os.path.dirname(cls.out))
        cls.args = ["opencue", "-o", cls.job, "--chunk", "3", "--cores", "2", "--show", "lrptest", "--service",
                    "lrpnoise", "--memory", "2g", "--lrpnoise", LRPNOISE, "--oiiotool", OIIOTOOL, "--",
                    *cls.trace, "-o", cls.out]
        r = farm_command(*cls.args)
        assert r.returncode == 0, r.stderr
        with open(cls.job) as f:
            cls.xml = f.read()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def frame(self, folder, f):
        return os.path.join(folder, "tt.%04d.exr" % f)

    def assert_frames_equal_one_machine(self):
        for f in range(1, self.FRAMES + 1):
            a, attrs_a = pixels(self.frame(os.path.dirname(self.out), f))
            b, attrs_b = pixels(self.frame(os.path.join(self.dir, "one"), f))
            self.assertTrue(np.array_equal(a, b), "frame %d differs from the one-machine run" % f)
            self.assertEqual(attrs_a["lrp:frame"], f)

    def test_a_spec_has_what_the_dtd_requires(self):
        root = check_spec(self, self.xml)
        self.assertEqual(root.findtext("show"), "lrptest")
        layers = root.findall("job/layers/layer")
        self.assertEqual([l.get("name") for l in layers], ["frames", "sheet"])
        frames, sheet = layers
        self.assertEqual((frames.findtext("range"), frames.findtext("chunk")), ("1-4", "3"))
        self.assertEqual(frames.findtext("cores"), "2.0")
        self.assertEqual(frames.findtext("memory"), "2g")
        self.assertEqual(frames.findtext("services/service"), "lrpnoise")
        self.assertEqual(sheet.get("type"), "Util")
        depend = root.find("depends/depend")
        self.assertEqual((depend.get("type"), depend.findtext("deplayer"), depend.findtext("onlayer")),
                         ("LAYER_ON_LAYER", "sheet", "frames"))
        self.assertIn("--frames #FRAME_START#-#FRAME_END# --resume", frames.findtext("cmd"))
        self.assertIn("--threads 2", frames.findtext("cmd"))

    def test_b_tasks_give_the_one_machine_turntable(self):
        root = ET.fromstring(self.xml)
        job = root.find("job").get("name")
        layers = root.findall("job/layers/layer")
        tasks = dispatch(layers[0], job)
        self.assertEqual([c for c, _ in tasks], [[1, 2, 3], [4]])
        # Any order: the last chunk first.
        for frames, cmd in reversed(tasks):
            r = run_task(cmd)
            self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_frames_equal_one_machine()
        # The contact sheet, once its layer's dependency is met.
        (_, cmd), = dispatch(layers[1], job)
        r = run_task(cmd)
        self.assertEqual(r.returncode, 0, r.stderr)
        sheet = oiio.ImageInput.open(os.path.join(os.path.dirname(self.out), "tt.sheet.exr"))
        self.assertIsNotNone(sheet, oiio.geterror())
        spec = sheet.spec()
        sheet.close()
        # 2 x 2 frames of 96 x 64, each fitted into 256 x 256.
        self.assertEqual((spec.width, spec.height, spec.nchannels), (512, 512, 3))
        # The `tasks` command and the function give the same commands.
        r = farm_command("tasks", "--chunk", "3", "--cores", "2", "--lrpnoise", LRPNOISE, "--oiiotool", OIIOTOOL, "--",
                         *self.trace, "-o", self.out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.splitlines(), [c for _, c in tasks] + [cmd])
        xml = farm.opencue_job(self.args[self.args.index("--") + 1:], chunk=3, cores=2, show="lrptest",
                               service="lrpnoise", memory="2g", lrpnoise=LRPNOISE, oiiotool=OIIOTOOL)
        self.assertEqual(xml, self.xml)

    def test_c_a_killed_task_retried_gives_the_same_bits(self):
        root = ET.fromstring(self.xml)
        frames_layer = root.findall("job/layers/layer")[0]
        (chunk, cmd), _ = dispatch(frames_layer, root.find("job").get("name"))
        folder = os.path.dirname(self.out)
        for f in (2, 3):
            if os.path.exists(self.frame(folder, f)):
                os.unlink(self.frame(folder, f))
        # The task starts; frame 1 is complete (kept), frame 2 is rendered; the farm kills the
        # task while it renders frame 3.
        p = subprocess.Popen(["/bin/sh", "-c", cmd], start_new_session=True, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 300
        while not os.path.exists(self.frame(folder, 2)) and p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        self.assertTrue(os.path.exists(self.frame(folder, 2)))
        # Nothing partial at a frame's path: frame 3 is absent or whole.
        killed_in_frame_3 = not os.path.exists(self.frame(folder, 3))
        print("killed while frame 3 rendered: %s" % killed_in_frame_3, file=sys.stderr)
        if not killed_in_frame_3:
            pixels(self.frame(folder, 3))
        # The retry: the same command.
        r = run_task(cmd)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_frames_equal_one_machine()


class UdimSet(unittest.TestCase):
    def test_tiles_give_the_one_machine_set(self):
        with tempfile.TemporaryDirectory(prefix="lrp_farm_udim_") as d:
            # A grey model: its tiles have one channel, Y, and the sheet must show it.
            render = ["render", os.path.join(os.environ["LRP_REF"], "grey_hist_auto.lrp"), "--texels", "40"]
            r = subprocess.run([LRPNOISE, *render, "--udim", "1001,1002,1011", "-o", os.path.join(d, "one.<UDIM>.exr")],
                               capture_output=True, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stderr)
            job = os.path.join(d, "udim.xml")
            r = farm_command("opencue", "-o", job, "--chunk", "2", "--lrpnoise", LRPNOISE, "--oiiotool", OIIOTOOL,
                             "--name", "udim_set", "--", *render, "--udim", "1001,1002,1011",
                             "-o", os.path.join(d, "set.<UDIM>.exr"))
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(job) as f:
                root = check_spec(self, f.read())
            layers = root.findall("job/layers/layer")
            # A chunk names a range of tiles: one layer per run of consecutive tiles.
            self.assertEqual([(l.get("name"), l.findtext("range")) for l in layers],
                             [("tiles_1001_1002", "1001-1002"), ("tiles_1011_1011", "1011"), ("sheet", "1001")])
            self.assertEqual(len(root.findall("depends/depend")), 2)
            for layer in layers:
                for _, cmd in dispatch(layer, "udim_set"):
                    r = run_task(cmd)
                    self.assertEqual(r.returncode, 0, r.stderr)
            for tile in (1001, 1002, 1011):
                a, attrs_a = pixels(os.path.join(d, "set.%d.exr" % tile))
                b, attrs_b = pixels(os.path.join(d, "one.%d.exr" % tile))
                self.assertTrue(np.array_equal(a, b), "tile %d differs" % tile)
                self.assertEqual(attrs_a["lrp:udim"], tile)
            sheet, _ = pixels(os.path.join(d, "set.sheet.exr"))
            self.assertGreater(float(sheet.std()), 1e-3, "a flat contact sheet")


class Plans(unittest.TestCase):
    def test_relative_paths_become_absolute(self):
        with tempfile.TemporaryDirectory(prefix="lrp_farm_rel_") as d:
            cwd = os.getcwd()
            os.chdir(d)
            try:
                open("m.lrp", "wb").close()
                p = farm.plan(["trace", "--model", "m.lrp", "--turntable", "2", "-oframes/tt.##.exr"])
                cmd = shlex.split(p.layers[0].task([1, 2]))
                self.assertEqual(cmd[cmd.index("--model") + 1], os.path.join(d, "m.lrp"))
                self.assertIn("-o" + os.path.join(d, "frames", "tt.##.exr"), cmd)
                self.assertEqual(p.files, [os.path.join(d, "frames", "tt.01.exr"), os.path.join(d, "frames", "tt.02.exr")])
                self.assertEqual(p.sheet_path, os.path.join(d, "frames", "tt.sheet.exr"))
            finally:
                os.chdir(cwd)

    def test_the_sheet_shows_at_most_64_frames(self):
        p = farm.plan(["trace", "--model", MODEL, "--turntable", "1000", "-o", "/f/tt.####.exr"])
        words = shlex.split(p.sheet.command.split(" && ")[0])
        inputs = [w for w in words if w.startswith("/f/tt.")][:-1]  # the last is the output
        self.assertEqual(len(inputs), 64)
        self.assertEqual((inputs[0], inputs[-1]), ("/f/tt.0001.exr", "/f/tt.1000.exr"))
        self.assertIn("8x8", words)


class Errors(unittest.TestCase):
    def test_one_line_and_no_job(self):
        with tempfile.TemporaryDirectory(prefix="lrp_farm_err_") as d:
            job = os.path.join(d, "job.xml")
            trace = ["trace", "--model", MODEL, "--turntable", "4"]
            cases = [
                ([], "the command must be trace"),
                (["--", "info", MODEL], "the command must be trace"),
                (["--", *trace], "has no -o"),
                (["--", *trace, "-o", os.path.join(d, "tt.exr")], "no ####"),
                (["--", "trace", "--model", MODEL, "--turntable", "0", "-o", "t.####.exr"], "--turntable"),
                (["--", *trace, "--frames", "3-9", "-o", "t.####.exr"], "outside"),
                (["--chunk", "0", "--", *trace, "-o", "t.####.exr"], "--chunk"),
                (["--", "render", MODEL, "-o", "s.<UDIM>.exr"], "no --udim"),
                (["--", "render", MODEL, "--udim", "999-1003", "-o", "s.<UDIM>.exr"], "1001 to 1999"),
                (["--", "render", MODEL, "--udim", "1001", "-o", "s.exr"], "no <UDIM>"),
                (["--show", "my show", "--", *trace, "-o", "t.####.exr"], "--show"),
            ]
            for extra, needle in cases:
                with self.subTest(args=extra):
                    r = farm_command("opencue", "-o", job, *extra)
                    self.assertEqual(r.returncode, 2, r.stderr)
                    lines = r.stderr.strip().splitlines()
                    self.assertEqual(len(lines), 1, r.stderr)
                    self.assertTrue(lines[0].startswith("lrpnoise.farm: error: "), lines[0])
                    self.assertIn(needle, lines[0])
                    self.assertFalse(os.path.exists(job))
            with self.assertRaises(ValueError):
                farm.plan(["render", MODEL, "-o", "s.<UDIM>.exr"])


if __name__ == "__main__":
    unittest.main(verbosity=2)
