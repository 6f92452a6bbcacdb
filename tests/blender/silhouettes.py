"""Renders silhouettes of the bundled head in poses given as (pitch, yaw,
roll), converted with the documented convention inside Blender, through the
file's camera with the Workbench engine, anti-aliasing off, transparent
film: the alpha channel is the mask. A pose may add a camera orbit,
P,Y,R,CAMERA_YAW,CAMERA_PITCH, built here from what docs/look.md says of
`--camera-yaw` and `--camera-pitch`: the file's camera turned about the
middle of the head's bounding box (the vertices that turn with the head:
the eyes, teeth, mouth and lashes, and the skin weighted over half to the
head joint), by the yaw about the vertical axis (+ toward the subject's
left) after the pitch about the horizontal one (+ raises the camera).

    blender -b --factory-startup --python silhouettes.py -- HEAD.glb OUT_DIR SIZE P,Y,R[,CY,CP] ...

Writes OUT_DIR/blender_P_Y_R[_CY_CP].png for each pose."""
import os
import sys

# Blender does not put the script's folder on the module path.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import math  # noqa: E402

import bpy  # noqa: E402
from mathutils import Matrix, Vector  # noqa: E402
from common import C, args, import_glb, pose_matrix, set_head_rotation  # noqa: E402

head, out, size, *poses = args()
import_glb(head)
scene = bpy.context.scene
scene.camera = next(o for o in bpy.data.objects if o.type == "CAMERA")
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.render_aa = "OFF"
scene.render.film_transparent = True
scene.render.resolution_x = int(size)
scene.render.resolution_y = int(size)
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGBA"
camera = scene.camera
rest_camera = camera.matrix_world.copy()


def head_middle():
    """The middle of the box of the vertices that turn with the head, at
    rest (Blender axes)."""
    points = []
    for o in bpy.data.objects:
        if o.type != "MESH":
            continue
        group = o.vertex_groups.get("HeadPivot")
        skinned = o.vertex_groups and o.name == "Skin"
        for v in o.data.vertices:
            if skinned:
                w = next((g.weight for g in v.groups if group and g.group == group.index), 0.0)
                if w <= 0.5:
                    continue
            points.append(o.matrix_world @ v.co)
    lo = Vector([min(p[i] for p in points) for i in range(3)])
    hi = Vector([max(p[i] for p in points) for i in range(3)])
    return (lo + hi) / 2


target = head_middle()
for spec in poses:
    values = [float(v) for v in spec.split(",")]
    pitch, yaw, roll = values[:3]
    camera_yaw, camera_pitch = values[3:5] if len(values) == 5 else (0.0, 0.0)
    # The orbit in glTF axes (yaw about +Y after pitch about +X, the
    # pitch negated so + raises the camera), expressed in Blender's.
    turn = C @ (Matrix.Rotation(math.radians(camera_yaw), 3, "Y")
                @ Matrix.Rotation(math.radians(-camera_pitch), 3, "X")) @ C.transposed()
    position = target + turn @ (rest_camera.translation - target)
    camera.matrix_world = Matrix.Translation(position) @ (turn @ rest_camera.to_3x3()).to_4x4()
    set_head_rotation(pose_matrix(pitch, yaw, roll))
    scene.render.filepath = os.path.join(out, f"blender_{spec.replace(',', '_')}.png")
    bpy.ops.render.render(write_still=True)
