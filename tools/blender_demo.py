# SPDX-License-Identifier: BSD-3-Clause
"""A textured sphere and plane in Blender's Cycles, shaded by an exported lrpnoise shader
(docs/osl.md): how a lookdev scene wires it.

Run as: BPY_PYTHON tools/blender_demo.py LRPNOISE MODEL.lrp OUT.png [--size 960x540] [--spp 64]
        [--texels 96] [--bump 1]

The sphere reads the texture through its UVs (u around, v from pole to pole: a Mapping node
doubles u so that texels stay square at the equator), the plane through its object coordinates.
Both use the shader's Color as the base colour of a Principled BSDF and its Normal (the height's
analytic gradient) as the shading normal; a sun and a sky-coloured world light them.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
import cycles_scene  # noqa: E402  (bpy and the wheel's bundled site-packages)
from cycles_scene import bpy  # noqa: E402


def material(name, shader, vector_socket_of, scale, bump):
    """A Principled BSDF fed by the shader; vector_socket_of(node_tree) gives its Vector."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.inputs["Roughness"].default_value = 0.6
    script = cycles_scene.script_node(nt, shader)
    script.inputs["Scale"].default_value = scale
    script.inputs["BumpStrength"].default_value = bump
    nt.links.new(vector_socket_of(nt), script.inputs["Vector"])
    nt.links.new(script.outputs["Color"], bsdf.inputs["Base Color"])
    nt.links.new(script.outputs["Normal"], bsdf.inputs["Normal"])
    nt.links.new(bsdf.outputs[0], out.inputs["Surface"])
    return mat


def uv_vector(nt):
    coords = nt.nodes.new("ShaderNodeTexCoord")
    mapping = nt.nodes.new("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = (2.0, 1.0, 1.0)  # u spans 2 pi r, v spans pi r
    nt.links.new(coords.outputs["UV"], mapping.inputs["Vector"])
    return mapping.outputs["Vector"]


def object_vector(nt):
    return nt.nodes.new("ShaderNodeTexCoord").outputs["Object"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("lrpnoise")
    ap.add_argument("model")
    ap.add_argument("output")
    ap.add_argument("--size", default="960x540")
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--texels", type=float, default=96.0, help="texture units (example pixels) per scene unit")
    ap.add_argument("--bump", type=float, default=1.0)
    a = ap.parse_args()
    width, height = (int(v) for v in a.size.split("x"))
    tmp = tempfile.mkdtemp(prefix="lrp_blender_demo_")
    shader = os.path.join(tmp, "texture.osl")
    r = subprocess.run([a.lrpnoise, "export-osl", a.model, "-o", shader], capture_output=True, text=True)
    if r.returncode:
        sys.exit(r.stderr.strip())

    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.shading_system = True
    sc.cycles.samples = a.spp
    sc.cycles.use_denoising = False
    sc.render.resolution_x, sc.render.resolution_y = width, height
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "PNG"
    sc.view_settings.view_transform = "AgX"
    sc.render.filepath = os.path.abspath(a.output)

    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.45, 0.55, 0.7, 1.0)
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.6
    sc.world = world
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 3.5
    sun.data.angle = math.radians(3.0)
    sun.rotation_euler = (math.radians(50), 0.0, math.radians(35))
    sc.collection.objects.link(sun)

    bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=1.0, location=(0, 0, 1.0))
    sphere = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    # A unit of the mapped UV is pi scene units on the unit sphere (u doubled: 2 pi around).
    sphere.data.materials.append(material("sphere", shader, uv_vector, a.texels * math.pi, a.bump))
    bpy.ops.mesh.primitive_plane_add(size=8.0, location=(0, 0, 0))
    plane = bpy.context.active_object
    plane.data.materials.append(material("plane", shader, object_vector, a.texels, a.bump))

    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.lens = 50
    cam.location = (4.2, -4.2, 2.9)
    sc.collection.objects.link(cam)
    target = bpy.data.objects.new("target", None)
    target.location = (0.0, 0.0, 0.8)
    sc.collection.objects.link(target)
    aim = cam.constraints.new("TRACK_TO")
    aim.target = target
    aim.track_axis, aim.up_axis = "TRACK_NEGATIVE_Z", "UP_Y"
    sc.camera = cam
    bpy.ops.render.render(write_still=True)
    print("blender_demo: wrote %s" % a.output)


if __name__ == "__main__":
    main()
