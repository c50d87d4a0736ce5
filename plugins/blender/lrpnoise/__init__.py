# SPDX-License-Identifier: BSD-3-Clause
"""lrpnoise in Blender's Shader Editor: "Add lrpnoise texture from image" analyses an example
with the project's CLI, exports its OSL shader and wires it into the material; "Re-analyse
lrpnoise texture" makes the selected one again with other options, in place (docs/blender.md).

Every failure reaches the user as a Blender report of one line, never a traceback."""
import os
import re
import tempfile
import time
import uuid

import bpy
from bpy.props import FloatProperty, StringProperty

from . import cli_runner, node_setup


# Preferences ------------------------------------------------------------------------------------

class LrpnoisePreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    cli_path: StringProperty(
        name="lrpnoise CLI", subtype="FILE_PATH", default="",
        description="The lrpnoise executable; empty: found on PATH")
    output_dir: StringProperty(
        name="Models and shaders", subtype="DIR_PATH", default="",
        description="Where models (.lrp) and shaders (.osl) are written; empty: a folder lrpnoise beside "
                    "the saved .blend file, or the system's temporary folder for an unsaved one")

    def draw(self, context):
        self.layout.prop(self, "cli_path")
        self.layout.prop(self, "output_dir")


def _preferences(context):
    addon = context.preferences.addons.get(__package__)
    return addon.preferences if addon is not None else None


def _output_dir(context):
    prefs = _preferences(context)
    if prefs is not None and prefs.output_dir:
        folder = bpy.path.abspath(prefs.output_dir)
    elif bpy.data.filepath:
        folder = bpy.path.abspath("//lrpnoise")
    else:
        folder = os.path.join(tempfile.gettempdir(), "lrpnoise_blender")
    os.makedirs(folder, exist_ok=True)
    return folder


def _file_stem(image):
    """A new name for a texture's model and shader: the image's stem made an identifier and a
    random suffix, so that two textures (of one image with other options, or of two images named
    alike) never share files."""
    stem = re.sub(r"[^A-Za-z0-9_]", "_", os.path.splitext(os.path.basename(image))[0]) or "texture"
    return "%s_%s" % (stem, uuid.uuid4().hex[:8])


def _analyse(context, image, max_kb, options, stem=None):
    """Runs the CLI on `image` into the files named `stem` (a new name when None): returns
    (shader source, model path, summary, seconds)."""
    prefs = _preferences(context)
    cli = cli_runner.find_cli(prefs.cli_path if prefs is not None else "")
    if not os.path.isfile(image):
        raise cli_runner.LrpError("no image file at %s" % image)
    folder = _output_dir(context)
    stem = stem or _file_stem(image)
    model = os.path.join(folder, stem + ".lrp")
    shader = os.path.join(folder, stem + ".osl")
    start = time.monotonic()
    summary = cli_runner.analyse_and_export(cli, image, model, shader, max_kb, options)
    with open(shader, encoding="utf-8") as f:
        source = f.read()
    return source, model, summary, time.monotonic() - start


def _example_width(source):
    """The example's width in pixels, from the exported shader's #define LRP_WIDTH."""
    m = re.search(r"^#define LRP_WIDTH ([0-9.eE+]+)$", source, re.M)
    return float(m.group(1)) if m else 0.0


def _selected_image(tree):
    """The file of the active Image Texture node, or (None, why not)."""
    node = tree.nodes.active if tree is not None else None
    if node is None or node.bl_idname != "ShaderNodeTexImage" or node.image is None:
        return None, "no image: select an Image Texture node with an image, or choose a file"
    image = node.image
    if image.packed_file is not None or image.source != "FILE" or not image.filepath:
        return None, "the image %r has no file of its own on disk (packed or generated): save it first" % image.name
    return bpy.path.abspath(image.filepath, library=image.library), None


# Operators --------------------------------------------------------------------------------------

class _Options:
    max_kb: FloatProperty(
        name="Model budget (KB)", default=64.0, min=4.0, max=256.0,
        description="Size budget of the model (analyze --max-kb): the shader carries its tables as "
                    "literals, and one over 1 MB is refused")
    analyze_options: StringProperty(
        name="Analysis options", default="",
        description="More options of lrpnoise analyze, as on its command line (e.g. --structure 0.3 --grey)")


class NODE_OT_lrpnoise_add_texture(_Options, bpy.types.Operator):
    """Analyse an example image with lrpnoise and add its texture to the material"""
    bl_idname = "node.lrpnoise_add_texture"
    bl_label = "Add lrpnoise texture from image"
    bl_options = {"REGISTER", "UNDO"}

    # SKIP_SAVE: Blender would otherwise fill an unset property from the last run's value, and a
    # second run would analyse the previous image again.
    filepath: StringProperty(
        name="Image", subtype="FILE_PATH", default="", options={"SKIP_SAVE"},
        description="The example image; empty: the active Image Texture node's image")
    filter_glob: StringProperty(default="*.png;*.jpg;*.jpeg;*.tif;*.tiff;*.exr;*.tga;*.bmp", options={"HIDDEN"})
    material: StringProperty(
        name="Material", default="", options={"SKIP_SAVE"},
        description="The material to add to; empty: the one in the Shader Editor, else the active object's")
    repeats: FloatProperty(
        name="Repeats per UV unit", default=4.0, min=1e-3, max=1e4,
        description="How many example widths one UV unit shows (the Script node's Scale is this times the "
                    "example's width in pixels)")

    def invoke(self, context, event):
        try:
            tree, _ = node_setup.material_tree(context, self.material, create=False)
            if not self.filepath and (tree is None or _selected_image(tree)[0] is None):
                context.window_manager.fileselect_add(self)
                return {"RUNNING_MODAL"}
        except Exception as e:  # never a traceback into the user's face
            self.report({"ERROR"}, "lrpnoise: unexpected %s: %s" % (type(e).__name__, e))
            return {"CANCELLED"}
        return self.execute(context)

    def execute(self, context):
        try:
            return self._execute(context)
        except cli_runner.LrpError as e:
            self.report({"ERROR"}, "lrpnoise: %s" % e)
        except Exception as e:  # never a traceback into the user's face
            self.report({"ERROR"}, "lrpnoise: unexpected %s: %s" % (type(e).__name__, e))
        return {"CANCELLED"}

    def _execute(self, context):
        tree, error = node_setup.material_tree(context, self.material)
        if error:
            raise cli_runner.LrpError(error)
        image = bpy.path.abspath(self.filepath) if self.filepath else None
        if image is None:
            image, error = _selected_image(tree)
            if error:
                raise cli_runner.LrpError(error)
        image = os.path.abspath(image)
        source, model, summary, seconds = _analyse(context, image, self.max_kb, self.analyze_options)
        text = bpy.data.texts.new(os.path.splitext(os.path.basename(model))[0] + ".osl")
        text.from_string(source)
        script = node_setup.add_texture_nodes(tree, text, _example_width(source) * self.repeats, self.report)
        if script is None:
            bpy.data.texts.remove(text)
            raise cli_runner.LrpError("Cycles did not compile the shader of %s (see the console)" % image)
        script[node_setup.IMAGE_KEY] = image
        script[node_setup.OPTIONS_KEY] = self.analyze_options
        script[node_setup.MAX_KB_KEY] = self.max_kb
        script[node_setup.MODEL_KEY] = model
        changed = node_setup.use_cycles_osl(context.scene)
        self.report({"INFO"}, "lrpnoise: %s analysed in %.1f s into %s" % (os.path.basename(image), seconds, model))
        if changed:
            self.report({"WARNING"}, "lrpnoise: the scene now renders with %s (the shader needs them)" %
                        ", ".join(changed))
        return {"FINISHED"}


class NODE_OT_lrpnoise_reanalyse(_Options, bpy.types.Operator):
    """Analyse the selected lrpnoise texture's image again with other options, replacing its shader
    in place (links and input values are kept)"""
    bl_idname = "node.lrpnoise_reanalyse"
    bl_label = "Re-analyse lrpnoise texture"
    bl_options = {"REGISTER", "UNDO"}

    material: StringProperty(name="Material", default="", options={"HIDDEN", "SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        # In the Shader Editor: only on an lrpnoise node. Elsewhere (a script naming the material)
        # execute() says what is missing.
        space = getattr(context, "space_data", None)
        if space is None or space.type != "NODE_EDITOR":
            return True
        tree = getattr(space, "edit_tree", None)
        return tree is not None and node_setup.is_lrpnoise_node(tree.nodes.active)

    def invoke(self, context, event):
        try:
            script = self._node(context)
            if script is not None:
                self.max_kb = float(script.get(node_setup.MAX_KB_KEY, self.max_kb))
                self.analyze_options = str(script.get(node_setup.OPTIONS_KEY, ""))
        except Exception as e:
            self.report({"ERROR"}, "lrpnoise: unexpected %s: %s" % (type(e).__name__, e))
            return {"CANCELLED"}
        return context.window_manager.invoke_props_dialog(self)

    def _node(self, context):
        tree, _ = node_setup.material_tree(context, self.material, create=False)
        node = tree.nodes.active if tree is not None else None
        return node if node_setup.is_lrpnoise_node(node) else None

    def execute(self, context):
        try:
            script = self._node(context)
            if script is None:
                raise cli_runner.LrpError("select an lrpnoise texture's Script node first")
            if script.mode != "INTERNAL" or script.script is None:
                raise cli_runner.LrpError("the node no longer holds its shader's text (Internal mode): add the texture again")
            image = str(script[node_setup.IMAGE_KEY])
            stem = os.path.splitext(os.path.basename(str(script.get(node_setup.MODEL_KEY, ""))))[0] or None
            source, model, summary, seconds = _analyse(context, image, self.max_kb, self.analyze_options, stem)
            text = script.script
            text.from_string(source)
            if not node_setup.compile_script(script, self.report):
                raise cli_runner.LrpError("Cycles did not compile the new shader of %s (see the console)" % image)
            script[node_setup.OPTIONS_KEY] = self.analyze_options
            script[node_setup.MAX_KB_KEY] = self.max_kb
            script[node_setup.MODEL_KEY] = model
            self.report({"INFO"}, "lrpnoise: %s analysed again in %.1f s" % (os.path.basename(image), seconds))
            return {"FINISHED"}
        except cli_runner.LrpError as e:
            self.report({"ERROR"}, "lrpnoise: %s" % e)
        except Exception as e:
            self.report({"ERROR"}, "lrpnoise: unexpected %s: %s" % (type(e).__name__, e))
        return {"CANCELLED"}


# Menus and registration -------------------------------------------------------------------------

def _add_menu(self, context):
    self.layout.separator()
    self.layout.operator(NODE_OT_lrpnoise_add_texture.bl_idname, text="lrpnoise Texture from Image...")


def _context_menu(self, context):
    if getattr(context.space_data, "tree_type", "") == "ShaderNodeTree":
        self.layout.separator()
        self.layout.operator(NODE_OT_lrpnoise_add_texture.bl_idname)
        self.layout.operator(NODE_OT_lrpnoise_reanalyse.bl_idname)


_classes = (LrpnoisePreferences, NODE_OT_lrpnoise_add_texture, NODE_OT_lrpnoise_reanalyse)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    bpy.types.NODE_MT_category_shader_texture.append(_add_menu)
    bpy.types.NODE_MT_context_menu.append(_context_menu)


def unregister():
    bpy.types.NODE_MT_context_menu.remove(_context_menu)
    bpy.types.NODE_MT_category_shader_texture.remove(_add_menu)
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
