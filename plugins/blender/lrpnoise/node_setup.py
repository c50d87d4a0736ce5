# SPDX-License-Identifier: BSD-3-Clause
"""The node tree an lrpnoise texture gets in a material: Texture Coordinate (UV) -> Mapping ->
the exported shader in a Script node -> Color into the Principled BSDF's Base Color, Normal into its
Normal (docs/blender.md). The shader lives in a text datablock (the Script node's Internal mode),
so that the .blend carries it and a re-analysis replaces it in place."""
import bpy

# Custom properties on the Script node: what made it, so that a re-analysis can make it again.
IMAGE_KEY = "lrpnoise_image"
OPTIONS_KEY = "lrpnoise_options"
MAX_KB_KEY = "lrpnoise_max_kb"
MODEL_KEY = "lrpnoise_model"


def is_lrpnoise_node(node):
    return node is not None and node.bl_idname == "ShaderNodeScript" and IMAGE_KEY in node


def compile_script(node, report):
    """Compiles the node's shader with Cycles' OSL compiler and updates its sockets (sockets that
    the new shader still has keep their values). Returns False when it did not compile."""
    import cycles.osl  # Cycles' own helper behind the Script node's update button
    return bool(cycles.osl.update_script_node(node, report))


def _find(tree, idname):
    return next((n for n in tree.nodes if n.bl_idname == idname), None)


def _output(tree):
    outputs = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"]
    active = [n for n in outputs if n.is_active_output]
    if active or outputs:
        return (active or outputs)[0]
    return tree.nodes.new("ShaderNodeOutputMaterial")


def add_texture_nodes(tree, text, scale, report):
    """Adds the Script node running `text` and wires it (see the module comment; in a node group
    without a Principled BSDF, Color and Normal are left for the user); returns it, or None when
    the shader did not compile (nothing is left in the tree then)."""
    script = tree.nodes.new("ShaderNodeScript")
    script.mode = "INTERNAL"
    script.script = text
    if not compile_script(script, report):
        tree.nodes.remove(script)
        return None
    script.label = "lrpnoise %s" % text.name
    script.inputs["Scale"].default_value = scale

    bsdf = _find(tree, "ShaderNodeBsdfPrincipled")
    in_group = tree.bl_idname == "ShaderNodeTree" and not any(m.node_tree == tree for m in bpy.data.materials)
    if bsdf is None and not in_group:
        bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
        output = _output(tree)
        bsdf.location = (output.location.x - 300.0, output.location.y)
        tree.links.new(bsdf.outputs["BSDF"], output.inputs["Surface"])
    coords = tree.nodes.new("ShaderNodeTexCoord")
    mapping = tree.nodes.new("ShaderNodeMapping")
    script.location = (bsdf.location.x - 260.0, bsdf.location.y) if bsdf is not None else (0.0, 0.0)
    mapping.location = (script.location.x - 220.0, script.location.y)
    coords.location = (mapping.location.x - 200.0, mapping.location.y)

    links = tree.links
    links.new(coords.outputs["UV"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], script.inputs["Vector"])
    if bsdf is not None:  # a node group without one: the user wires its outputs
        links.new(script.outputs["Color"], bsdf.inputs["Base Color"])
        links.new(script.outputs["Normal"], bsdf.inputs["Normal"])
    for node in tree.nodes:
        node.select = False
    script.select = True
    tree.nodes.active = script
    return script


def use_cycles_osl(scene):
    """Cycles on the CPU with OSL: what a Script node needs to render. Returns what was changed,
    as words for the report (empty when the scene already had it)."""
    changed = []
    if scene.render.engine != "CYCLES":
        scene.render.engine = "CYCLES"
        changed.append("render engine Cycles")
    if scene.cycles.device != "CPU":
        scene.cycles.device = "CPU"
        changed.append("device CPU")
    if not scene.cycles.shading_system:
        scene.cycles.shading_system = True
        changed.append("Open Shading Language on")
    return changed


def material_tree(context, name, create=True):
    """The shader node tree to add to: the material `name`'s; else the tree shown in the Shader
    Editor (a node group's when one is open); else the active object's active material's (the
    material made when the object has none and `create`). Returns (tree, error)."""
    if name:
        mat = bpy.data.materials.get(name)
        if mat is None:
            return None, "no material named %r" % name
        if not mat.use_nodes:
            if not create:
                return None, "the material %r has no nodes" % mat.name
            mat.use_nodes = True
        return mat.node_tree, None
    space = getattr(context, "space_data", None)
    if space is not None and space.type == "NODE_EDITOR" and getattr(space, "tree_type", "") == "ShaderNodeTree":
        tree = getattr(space, "edit_tree", None)
        if tree is not None:
            return tree, None
    obj = getattr(context, "object", None)
    mat = obj.active_material if obj is not None else None
    if mat is None and create and obj is not None and obj.type in {"MESH", "CURVE", "SURFACE", "META", "FONT"}:
        mat = bpy.data.materials.new("lrpnoise")
        obj.data.materials.append(mat)
    if mat is None:
        return None, "no material: select an object or open a material in the Shader Editor"
    if not mat.use_nodes:
        if not create:
            return None, "the material %r has no nodes" % mat.name
        mat.use_nodes = True
    return mat.node_tree, None
