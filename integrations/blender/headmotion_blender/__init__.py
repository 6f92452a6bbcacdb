"""headmotion for Blender: animates the rig already in the scene from a
speech recording, without importing a second copy of the character.

The add-on runs the `headmotion` binary (`headmotion export AUDIO -o
take.json --shape-names NAMES`), which matches the rig's shape-key names
exactly as `headmotion render` matches a rig's shapes (ARKit, ICT,
Maya-prefixed and canonical spellings), so no second name matcher lives
here. On the active object (a mesh with shape keys, an armature with a head
bone, or a mesh bound to one) it keys:

- every shape key the take names, at the scene's frame rate, frame 1 = 0 s;
- the head bone's rotation (a bone named `Head`, any case, after a
  `prefix:` or `prefix.`), the project's pose convention carried into
  Blender's Z-up axes;
- eye bones (`LeftEye`, `eye.L`, `Eye_R`, ...; children of the head) by the
  gaze, or else the eye-direction shape keys (`eyeLookInLeft`, ...);
- and adds the audio as a sound strip at frame 1.

Errors are reported in Blender's way (the status bar, or the operator's
RuntimeError for scripts), never as tracebacks.
"""

import json
import math
import os
import subprocess
import tempfile
from fractions import Fraction

import bpy
from bpy.props import FloatProperty, StringProperty
from mathutils import Matrix, Quaternion

bl_info = {
    "name": "headmotion",
    "author": "headmotion contributors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar > headmotion",
    "description": "Head motion, lips, blinks and gaze from speech, keyed on your own rig",
    "category": "Animation",
}

# The project's axes (glTF's: +Y up, face along +Z) in Blender's (+Z up,
# face along -Y): (x, y, z) -> (x, -z, y), as Blender's glTF importer maps them.
C = Matrix(((1, 0, 0), (0, 0, -1), (0, 1, 0)))


class HeadmotionError(Exception):
    """A problem to report to the user (no traceback)."""


def head_rotation(pitch, yaw, roll):
    """R = Ry(yaw) Rx(pitch) Rz(roll) in the project's axes, in Blender's."""
    r = (Matrix.Rotation(math.radians(yaw), 3, "Y")
         @ Matrix.Rotation(math.radians(pitch), 3, "X")
         @ Matrix.Rotation(math.radians(roll), 3, "Z"))
    return C @ r @ C.transposed()


def gaze_rotation(yaw, pitch):
    """The eye's turn in the head (+yaw toward the subject's left, +pitch
    up), in Blender's axes."""
    g = Matrix.Rotation(math.radians(yaw), 3, "Y") @ Matrix.Rotation(math.radians(-pitch), 3, "X")
    return C @ g @ C.transposed()


def _bare(name):
    """A bone name without its rig prefix (`mixamorig:Head`, `DEF-head`)."""
    for sep in (":", "|"):
        name = name.rsplit(sep, 1)[-1]
    for prefix in ("DEF-", "ORG-", "MCH-", "def_", "b_"):
        if name.startswith(prefix):
            name = name[len(prefix):]
    return name.lower()


def find_head_bone(armature):
    for bone in armature.pose.bones:
        if _bare(bone.name) == "head":
            return bone
    return None


def eye_side(name):
    """'L' or 'R' for an eyeball bone's name, else None."""
    n = _bare(name).replace(".", "_").replace("-", "_").replace(" ", "_")
    if "eye" not in n or any(w in n for w in ("lid", "brow", "lash", "target", "look")):
        return None
    stem = n.replace("eyeball", "eye")
    if stem in ("lefteye", "eye_l", "eye_left", "l_eye", "left_eye", "eyeleft", "eyel"):
        return "L"
    if stem in ("righteye", "eye_r", "eye_right", "r_eye", "right_eye", "eyeright", "eyer"):
        return "R"
    return None


def find_eye_bones(armature, head):
    """Eye bones below the head bone."""
    if head is None:
        return []
    return [b for b in armature.pose.bones
            if eye_side(b.name) and head in b.parent_recursive]


def scene_rate(scene):
    """The scene's frame rate as an exact fraction string (24000/1001 for
    23.976)."""
    rate = Fraction(scene.render.fps) / Fraction(scene.render.fps_base).limit_denominator(1001)
    return f"{rate.numerator}/{rate.denominator}" if rate.denominator != 1 else str(rate.numerator)


def targets(obj):
    """(meshes with shape keys, armature or None) for the active object."""
    if obj is None:
        raise HeadmotionError("select the character: a mesh with shape keys or an armature with a Head bone")
    armature = None
    meshes = []
    if obj.type == "ARMATURE":
        armature = obj
        meshes = [c for c in obj.children_recursive if c.type == "MESH"]
    elif obj.type == "MESH":
        meshes = [obj]
        armature = obj.find_armature()
        if armature is None and obj.parent is not None and obj.parent.type == "ARMATURE":
            armature = obj.parent
    else:
        raise HeadmotionError(f"{obj.name} is a {obj.type.lower()}: select a mesh with shape keys or an armature")
    meshes = [m for m in meshes if m.data.shape_keys and len(m.data.shape_keys.key_blocks) > 1]
    return meshes, armature


def run_headmotion(binary, audio, rate, names, text_path, style, motion_scale):
    """Runs `headmotion export` and returns the take (a dict)."""
    with tempfile.TemporaryDirectory(prefix="headmotion-") as tmp:
        names_path = os.path.join(tmp, "names.txt")
        with open(names_path, "w", encoding="utf-8") as f:
            f.write("\n".join(names) + "\n")
        take_path = os.path.join(tmp, "take.json")
        cmd = [binary, "export", audio, "-o", take_path, "--fps", rate,
               "--shape-names", names_path, f"--motion-scale={motion_scale}"]
        if text_path:
            cmd += ["--text", bpy.path.abspath(text_path)]
        if style:
            cmd += ["--style", style]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as e:
            raise HeadmotionError(f"cannot run {binary}: {e.strerror} (set the binary in the add-on's preferences)")
        if done.returncode != 0:
            lines = [l for l in done.stderr.splitlines() if l.strip()]
            raise HeadmotionError(lines[-1] if lines else f"{binary} exited with {done.returncode}")
        with open(take_path, encoding="utf-8") as f:
            return json.load(f)


def key_curve(action, data_path, index, frames, values, group=None):
    """One F-curve with a linear key per frame (replacing any before)."""
    old = action.fcurves.find(data_path, index=index)
    if old is not None:
        action.fcurves.remove(old)
    curve = action.fcurves.new(data_path, index=index, action_group=group or "")
    curve.keyframe_points.add(len(frames))
    co = [c for pair in zip(frames, values) for c in pair]
    curve.keyframe_points.foreach_set("co", co)
    curve.keyframe_points.foreach_set("interpolation", [1] * len(frames))  # LINEAR
    curve.update()


def ensure_action(id_data, name):
    if id_data.animation_data is None:
        id_data.animation_data_create()
    if id_data.animation_data.action is None:
        id_data.animation_data.action = bpy.data.actions.new(name)
    return id_data.animation_data.action


def key_bone(armature, bone, rotations, frames):
    """Keys `bone`'s local rotation so it turns by each armature-space
    rotation about its own head: L = B^-1 M B with B its rest orientation."""
    rest = bone.bone.matrix_local.to_3x3()
    rest_q = rest.to_quaternion()
    world = armature.matrix_world.to_3x3().normalized()
    bone.rotation_mode = "QUATERNION"
    prev = Quaternion()
    values = [[], [], [], []]
    for m in rotations:
        local = world.inverted() @ m @ world
        q = (rest_q.inverted() @ local.to_quaternion() @ rest_q).normalized()
        if q.dot(prev) < 0:
            q.negate()
        prev = q
        for i in range(4):
            values[i].append(q[i])
    action = ensure_action(armature, f"{armature.name}_headmotion")
    path = f'pose.bones["{bpy.utils.escape_identifier(bone.name)}"].rotation_quaternion'
    for i in range(4):
        key_curve(action, path, i, frames, values[i], group=bone.name)


def animate(context, audio, text_path="", style="", motion_scale=1.0, binary=""):
    """Keys the active object's rig from `audio`; returns a summary line."""
    scene = context.scene
    if not audio or not os.path.isfile(bpy.path.abspath(audio)):
        raise HeadmotionError(f"{audio or '(no file)'}: no such audio file")
    audio = bpy.path.abspath(audio)
    meshes, armature = targets(context.active_object)
    head = find_head_bone(armature) if armature else None
    eyes = find_eye_bones(armature, head) if armature else []
    if not meshes and head is None:
        raise HeadmotionError("the selection has no shape keys and no Head bone to animate")
    names = sorted({k.name for m in meshes for k in m.data.shape_keys.key_blocks[1:]})
    if not binary:
        prefs = context.preferences.addons.get(__name__)
        binary = (prefs.preferences.binary if prefs else "") or "headmotion"
    take = run_headmotion(bpy.path.abspath(binary) if binary != "headmotion" else binary,
                          audio, scene_rate(scene), names or ["none"], text_path, style, motion_scale)
    n = take["frames"]
    start = 1
    frames = [start + k for k in range(n)]
    keyed = 0
    shapes = {s["name"]: s for s in take["shapes"]}
    for mesh in meshes:
        key = mesh.data.shape_keys
        action = ensure_action(key, f"{mesh.name}_headmotion_shapes")
        for block in key.key_blocks[1:]:
            s = shapes.get(block.name)
            # Eyes with bones of their own turn by the bones, not by shapes.
            if s is None or (s["gaze"] and eyes):
                continue
            path = f'key_blocks["{bpy.utils.escape_identifier(block.name)}"].value'
            key_curve(action, path, 0, frames, s["weights"])
            keyed += 1
    if head is not None:
        heads = [head_rotation(p, y, r) for p, y, r in
                 zip(take["pitch_deg"], take["yaw_deg"], take["roll_deg"])]
        key_bone(armature, head, heads, frames)
        gazes = [gaze_rotation(y, p) for y, p in zip(take["gaze_yaw_deg"], take["gaze_pitch_deg"])]
        for eye in eyes:
            key_bone(armature, eye, gazes, frames)
    # The audio at frame 1, replacing a strip this add-on added before.
    if scene.sequence_editor is None:
        scene.sequence_editor_create()
    strips = scene.sequence_editor.sequences
    old = strips.get("headmotion audio")
    if old is not None:
        strips.remove(old)
    strips.new_sound("headmotion audio", audio, channel=1, frame_start=start)
    scene.frame_start = start
    scene.frame_end = max(scene.frame_end, start + n - 1)
    parts = [f"{keyed} shape keys"]
    if head is not None:
        parts.append(f"bone {head.name}")
    if eyes:
        parts.append(" and ".join(e.name for e in eyes))
    return f"headmotion: {n} frames at {scene_rate(scene)} fps on " + ", ".join(parts)


class HEADMOTION_OT_animate(bpy.types.Operator):
    """Animate the selected rig from a speech recording with headmotion"""
    bl_idname = "headmotion.animate"
    bl_label = "Animate from Speech"
    bl_options = {"REGISTER", "UNDO"}

    filepath: StringProperty(name="Audio", subtype="FILE_PATH",
                             description="Speech: WAV, FLAC, MP3, Ogg, M4A")
    text_path: StringProperty(name="Transcript", subtype="FILE_PATH", default="",
                              description="Optional transcript (.txt) for the lip sync")
    style: StringProperty(name="Style", default="",
                          description="Optional motion style (see headmotion synth --help)")
    motion_scale: FloatProperty(name="Motion Scale", default=1.0, min=0.0, max=4.0,
                                description="Scale of the head motion")
    binary: StringProperty(name="Binary", subtype="FILE_PATH", default="",
                           description="headmotion executable (default: the preference, else headmotion on PATH)")

    def execute(self, context):
        try:
            summary = animate(context, self.filepath, self.text_path, self.style,
                              self.motion_scale, self.binary)
        except HeadmotionError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, summary)
        return {"FINISHED"}

    def invoke(self, context, event):
        if self.filepath:
            return self.execute(context)
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}


class HEADMOTION_PT_panel(bpy.types.Panel):
    bl_label = "headmotion"
    bl_idname = "HEADMOTION_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "headmotion"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.headmotion
        layout.label(text=f"Rig: {context.active_object.name if context.active_object else '(none)'}")
        layout.prop(settings, "audio")
        layout.prop(settings, "text_path")
        layout.prop(settings, "style")
        layout.prop(settings, "motion_scale")
        op = layout.operator(HEADMOTION_OT_animate.bl_idname, icon="SPEAKER")
        op.filepath = settings.audio
        op.text_path = settings.text_path
        op.style = settings.style
        op.motion_scale = settings.motion_scale


class HeadmotionSettings(bpy.types.PropertyGroup):
    audio: StringProperty(name="Audio", subtype="FILE_PATH")
    text_path: StringProperty(name="Transcript", subtype="FILE_PATH")
    style: StringProperty(name="Style")
    motion_scale: FloatProperty(name="Motion Scale", default=1.0, min=0.0, max=4.0)


class HeadmotionPreferences(bpy.types.AddonPreferences):
    bl_idname = __name__

    binary: StringProperty(name="headmotion binary", subtype="FILE_PATH", default="",
                           description="Path to the headmotion executable (empty: headmotion on PATH)")

    def draw(self, context):
        self.layout.prop(self, "binary")


CLASSES = (HeadmotionSettings, HeadmotionPreferences, HEADMOTION_OT_animate, HEADMOTION_PT_panel)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.headmotion = bpy.props.PointerProperty(type=HeadmotionSettings)


def unregister():
    del bpy.types.Scene.headmotion
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
