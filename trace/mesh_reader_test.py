# SPDX-License-Identifier: BSD-3-Clause
"""`lrpnoise trace` on hostile mesh files (docs/trace.md, "Limits"): each is a one-line error
within seconds and bounded memory, and the reader's child process never outlives the command.

Run as: /usr/bin/python3 mesh_reader_test.py LRPNOISE DATA_DIR [unittest args]
"""
import base64
import json
import os
import resource
import signal
import struct
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
import model_cache  # noqa: E402
from image_files import TempDirCase  # noqa: E402

LRPNOISE = None
DATA = None


def gltf(nodes, uri=None):
    """A glTF of one triangle (embedded, or in the buffer file `uri`) under `nodes`, whose last
    node holds the mesh."""
    data = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    buffer = {"byteLength": len(data)}
    buffer["uri"] = uri if uri else "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    return json.dumps({
        "asset": {"version": "2.0"}, "buffers": [buffer],
        "bufferViews": [{"buffer": 0, "byteLength": len(data)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": nodes, "scenes": [{"nodes": [0]}], "scene": 0})


def ply_claiming(indices):
    """An ASCII PLY of three vertices whose one face claims `indices` indices."""
    return ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            f"property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n"
            f"0 0 0\n1 0 0\n0 1 0\n{indices} 0 1 2\n")


def children_of(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(p) for p in f.read().split()]
    except OSError:
        return []


def alive(pid):
    """Running or sleeping: not gone, not a zombie waiting for its new parent to reap it."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except OSError:
        return False


class MeshReader(TempDirCase):
    def setUp(self):
        super().setUp()
        self.model = self.path("m.lrp")
        r = model_cache.analysed(LRPNOISE, os.path.join(DATA, "brick.png"), self.model)
        self.assertTrue(r is None or r.returncode == 0, r and r.stderr)

    def write(self, name, text):
        with open(self.path(name), "w" if isinstance(text, str) else "wb") as f:
            f.write(text)
        return self.path(name)

    def trace(self, mesh, *extra, limit=60, cwd=None):
        """trace of `mesh` at 8x8, one sample; its result, wall seconds and the peak resident size
        of its children (the reader), in MB."""
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        start = time.time()
        r = subprocess.run([LRPNOISE, "trace", "--model", self.model, mesh, "--mapping", "object",
                            "--size", "8x8", "--spp", "1", "-o", self.path("o.exr"), *map(str, extra)],
                           capture_output=True, text=True, timeout=limit, stdin=subprocess.DEVNULL, cwd=cwd)
        seconds = time.time() - start
        peak = max(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, before) / 1024
        return r, seconds, peak

    def assertRefused(self, mesh, *words, seconds=3, cwd=None):
        r, took, peak = self.trace(mesh, cwd=cwd)
        print(f"[mesh] {os.path.basename(mesh)}: {took:.2f} s: {r.stderr.strip()}", file=sys.stderr)
        self.assertEqual(r.returncode, 1, r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertTrue(lines[0].startswith("lrpnoise: error: \"" + mesh + "\": "), lines[0])
        self.assertEqual(len(lines[0].split('"' + mesh + '"')), 2, lines[0])  # named once
        for w in words:
            self.assertIn(w, lines[0])
        self.assertLess(took, seconds)
        self.assertFalse(os.path.exists(self.path("o.exr")))
        return took, peak

    # ---- References: regular files in the mesh's folder, never a FIFO or a device

    def test_references_that_would_hang_or_leak_are_refused(self):
        os.mkfifo(self.path("fifo.bin"))
        os.symlink("/dev/zero", self.path("zero.bin"))
        cases = {
            "fifo.bin": "not a regular file", "zero.bin": "not a regular file",
            "/etc/passwd": "outside the mesh's folder", "/dev/zero": "outside the mesh's folder",
            "../../etc/passwd": "outside the mesh's folder", "missing.bin": "does not exist",
        }
        for i, (uri, why) in enumerate(cases.items()):
            self.write(f"r{i}.gltf", gltf([{"mesh": 0}], uri))
            # Named from its folder, assimp passes an absolute URI as it is (from elsewhere it
            # joins it to the folder's path: not found there).
            self.assertRefused(f"r{i}.gltf", 'refers to "', uri + '"', why, cwd=self.dir)
            self.assertRefused(self.path(f"r{i}.gltf"), 'refers to "', uri + '"')
        # An OBJ whose material library is a FIFO: the library is skipped (assimp goes on
        # without materials, as it does for a missing one) and the mesh renders.
        os.mkfifo(self.path("fifo.mtl"))
        obj = self.write("fifo.obj", "mtllib fifo.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
        r, took, _ = self.trace(obj)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertLess(took, 10)
        # A buffer file in a subfolder is the mesh's own: read.
        os.mkdir(self.path("buffers"))
        with open(self.path("buffers/tri.bin"), "wb") as f:
            f.write(struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0))
        r, _, _ = self.trace(self.write("sub.gltf", gltf([{"mesh": 0}], "buffers/tri.bin")))
        self.assertEqual(r.returncode, 0, r.stderr)

    # ---- Caps on the content, checked before assimp reads

    def test_node_graphs_past_the_caps_are_refused_at_once(self):
        # 23 nodes, each listing the next one twice: 2^22 instances of the triangle.
        doubling = [{"children": [i + 1, i + 1]} for i in range(22)] + [{"mesh": 0}]
        self.assertRefused(self.write("doubling.gltf", gltf(doubling)), "more than 1048576 instances")
        # A chain of 100,000 nodes: assimp's recursion overflows its stack past about 10,000.
        chain = [{"children": [i + 1]} for i in range(99999)] + [{"mesh": 0}]
        self.assertRefused(self.write("deep.gltf", gltf(chain)), "deeper than 4096 levels")
        cycle = [{"children": [1]}, {"children": [0], "mesh": 0}]
        self.assertRefused(self.write("cycle.gltf", gltf(cycle)), "its own ancestor")
        # Under the caps: a chain of 1,000 and 2^10 instances render.
        for name, nodes in (("chain.gltf", [{"children": [i + 1]} for i in range(999)] + [{"mesh": 0}]),
                            ("tree.gltf", [{"children": [i + 1, i + 1]} for i in range(10)] + [{"mesh": 0}])):
            r, _, _ = self.trace(self.write(name, gltf(nodes)))
            self.assertEqual(r.returncode, 0, r.stderr)

    def test_obj_objects_past_the_cap_are_refused_at_once(self):
        # 200,000 objects of one shared triangle (3.5 MB): assimp's name lookup is quadratic.
        body = "".join(f"o part{i}\nf 1 2 3\n" for i in range(200000))
        self.assertRefused(self.write("objects.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + body),
                           "more than 20000 OBJ objects")
        # One name repeated is one object.
        body = "o same\nf 1 2 3\n" * 30000
        r, _, _ = self.trace(self.write("same.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + body))
        self.assertEqual(r.returncode, 0, r.stderr)

    # ---- The reader's limits: CPU time and memory

    def test_a_face_claiming_millions_of_indices_hits_a_limit(self):
        # 10 M indices: over 110 s of CPU in assimp's PLY reader before the limits.
        took, _ = self.assertRefused(self.write("slow.ply", ply_claiming(10_000_000)), "CPU-time limit (5 s",
                                     seconds=12)
        # 100 M: gigabytes before the limits; now the reader stops at its address-space limit.
        # (The sanitizer builds run without that limit; this test runs the Release build.)
        _, peak = self.assertRefused(self.write("big.ply", ply_claiming(100_000_000)), "memory limit", seconds=12)
        print(f"[mesh] limits: CPU stop after {took:.1f} s; reader peak {peak:.0f} MB", file=sys.stderr)
        self.assertLess(peak, 1600)

    def test_binary_stl_with_a_zero_header_is_read(self):
        # The PLY header check used to run on it (zeros are line ends to assimp's line reader).
        tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
        r, _, _ = self.trace(self.write("zero.stl", bytes(80) + struct.pack("<I", 1) + tri))
        self.assertEqual(r.returncode, 0, r.stderr)

    # ---- The reader dies with the command

    def test_reader_never_outlives_the_command(self):
        slow = self.write("slow.ply", ply_claiming(10_000_000))
        for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGKILL):
            proc = subprocess.Popen([LRPNOISE, "trace", "--model", self.model, slow, "--mapping", "object",
                                     "-o", self.path("o.exr")], stdin=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True, start_new_session=True)
            end = time.time() + 20
            while not children_of(proc.pid) and time.time() < end:
                time.sleep(0.02)
            readers = children_of(proc.pid)
            self.assertEqual(len(readers), 1, "no reader process seen")
            time.sleep(0.3)
            os.kill(proc.pid, sig)
            _, err = proc.communicate(timeout=10)
            end = time.time() + 2
            while alive(readers[0]) and time.time() < end:
                time.sleep(0.02)
            self.assertFalse(alive(readers[0]), f"the reader outlived the command ({sig.name})")
            self.assertEqual(proc.returncode, -sig)
            if sig != signal.SIGKILL:
                self.assertIn("interrupted; no file written", err)
            self.assertFalse(os.path.exists(self.path("o.exr")))


if __name__ == "__main__":
    LRPNOISE = os.path.abspath(sys.argv[1])
    DATA = os.path.abspath(sys.argv[2])
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
