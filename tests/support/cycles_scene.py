# SPDX-License-Identifier: BSD-3-Clause
"""Blender's Cycles from the bpy wheel, for the OSL tests, benchmark and demo (docs/osl.md).

Importing this module imports bpy and puts the wheel's bundled site-packages (oslquery, which
cycles.osl needs, and OpenImageIO) on sys.path. plane_scene() builds the scene the OSL tests and
the benchmark share (and snap_to_pixel_centres() the unfiltered reads): an orthographic camera over a square plane of `units` object units seen by
`pixels` x `pixels` pixels, one Emission material, Cycles on the CPU with OSL, one sample.
"""
import atexit
import glob
import os
import shutil
import sys
import tempfile

import bpy

# bpy/<version>/scripts/modules/bpy/__init__.py; the bundled Python is bpy/<version>/python.
_version_dir = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(bpy.__file__)))))
sys.path[:0] = glob.glob(os.path.join(_version_dir, "python", "lib", "python3*", "site-packages"))
import _cycles  # noqa: E402,F401  (osl_compile)
import cycles.osl  # noqa: E402,F401  (update_script_node)


def plane_scene(pixels, units, threads, out, filter_width=None):
    """Resets Blender to an empty scene and builds the plane; returns (node_tree, emission). Object
    coordinates run from (0, 0) to (units, units), +y up the image."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.shading_system = True
    sc.cycles.samples = 1
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.use_denoising = False
    sc.cycles.max_bounces = 0
    if filter_width is not None:
        sc.cycles.filter_width = filter_width
    sc.render.threads_mode = "FIXED"
    sc.render.threads = threads
    sc.render.resolution_x = sc.render.resolution_y = pixels
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "OPEN_EXR"
    sc.render.image_settings.color_depth = "32"
    sc.render.image_settings.exr_codec = "NONE"
    sc.view_settings.view_transform = "Standard"
    sc.render.filepath = out
    sc.world = bpy.data.worlds.new("w")
    n = float(units)
    mesh = bpy.data.meshes.new("plane")
    mesh.from_pydata([(0, 0, 0), (n, 0, 0), (n, n, 0), (0, n, 0)], [], [(0, 1, 2, 3)])
    plane = bpy.data.objects.new("plane", mesh)
    sc.collection.objects.link(plane)
    cam_data = bpy.data.cameras.new("cam")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = n
    cam = bpy.data.objects.new("cam", cam_data)
    cam.location = (n / 2, n / 2, 10.0)
    sc.collection.objects.link(cam)
    sc.camera = cam
    mat = bpy.data.materials.new("m")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    output = nt.nodes.new("ShaderNodeOutputMaterial")
    emission = nt.nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 1.0
    nt.links.new(emission.outputs[0], output.inputs["Surface"])
    plane.data.materials.append(mat)
    return nt, emission


def snap_to_pixel_centres(nt, vector):
    """Vector's x and y snapped to floor(.) + 1/2 with Math nodes: the pixel centres of a plane
    whose object units are pixels, without derivatives (so an exported shader reads it
    unfiltered). Returns the snapped socket."""
    split = nt.nodes.new("ShaderNodeSeparateXYZ")
    join = nt.nodes.new("ShaderNodeCombineXYZ")
    nt.links.new(vector, split.inputs[0])
    for k in range(2):
        floor = nt.nodes.new("ShaderNodeMath")
        floor.operation = "FLOOR"
        nt.links.new(split.outputs[k], floor.inputs[0])
        half = nt.nodes.new("ShaderNodeMath")
        half.operation = "ADD"
        half.inputs[1].default_value = 0.5
        nt.links.new(floor.outputs[0], half.inputs[0])
        nt.links.new(half.outputs[0], join.inputs[k])
    return join.outputs[0]


_compiled = {}  # (source path, mtime, size) -> its .oso, compiled once per process
_oso_dir = tempfile.mkdtemp(prefix="lrp_cycles_oso_")
atexit.register(shutil.rmtree, _oso_dir, True)


def compiled(shader):
    """The .oso of the .osl file `shader`, compiled by Cycles' OSL compiler once per process
    (into a temporary folder, never beside the source); raises when it does not compile."""
    st = os.stat(shader)
    key = (os.path.abspath(shader), st.st_mtime_ns, st.st_size)
    if key not in _compiled:
        oso = os.path.join(_oso_dir, "%d_%s.oso" % (len(_compiled), os.path.splitext(os.path.basename(shader))[0]))
        if not _cycles.osl_compile(shader, oso):
            raise RuntimeError("Cycles did not compile %s" % shader)
        _compiled[key] = oso
    return _compiled[key]


def script_node(nt, shader):
    """A Script node running the .osl file `shader` (compiled once, then its .oso: a scene per
    render does not compile again); raises when Cycles does not compile it (a failed compile does
    not fail a render: it renders the unlinked default)."""
    script = nt.nodes.new("ShaderNodeScript")
    script.mode = "EXTERNAL"
    script.filepath = compiled(shader)
    messages = []
    if not cycles.osl.update_script_node(script, lambda kind, text: messages.append(text)):
        raise RuntimeError("Cycles did not load %s: %s" % (shader, messages))
    return script
