"""Renders silhouettes of the bundled head in poses given as (pitch, yaw,
roll), converted with the documented convention inside Blender, through the
file's camera with the Workbench engine, anti-aliasing off, transparent
film: the alpha channel is the mask.

    blender -b --factory-startup --python silhouettes.py -- HEAD.glb OUT_DIR SIZE P,Y,R [P,Y,R ...]

Writes OUT_DIR/blender_P_Y_R.png for each pose."""
import os
import sys

# Blender does not put the script's folder on the module path.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402
from common import args, import_glb, pose_matrix, set_head_rotation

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
for spec in poses:
    pitch, yaw, roll = (float(v) for v in spec.split(","))
    set_head_rotation(pose_matrix(pitch, yaw, roll))
    scene.render.filepath = os.path.join(out, f"blender_{spec.replace(',', '_')}.png")
    bpy.ops.render.render(write_still=True)
