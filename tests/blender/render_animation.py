"""Renders a `headmotion export` GLB frame by frame with Blender's Workbench
engine (anti-aliasing off), for the speed comparison in
scripts/bench-vs-blender.sh.

    blender -b --factory-startup --python render_animation.py -- EXPORT.glb FPS WIDTHxHEIGHT FRAMES OUT_DIR

Prints `blender-render-seconds S` (the rendering loop alone)."""
import os
import sys
import time

# Blender does not put the script's folder on the module path.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402
from common import args  # noqa: E402

glb, fps, size, frames, out = args()
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
# The importer maps animation times to frames at the scene rate.
scene.render.fps = int(fps)
bpy.ops.import_scene.gltf(filepath=glb)
scene = bpy.context.scene
scene.camera = next(o for o in bpy.data.objects if o.type == "CAMERA")
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.render_aa = "OFF"
width, _, height = size.partition("x")
scene.render.resolution_x = int(width)
scene.render.resolution_y = int(height or width)
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGBA"
scene.render.image_settings.compression = 15
scene.frame_start = 0
scene.frame_end = int(frames) - 1
scene.render.filepath = os.path.join(out, "frame_######")
start = time.perf_counter()
bpy.ops.render.render(animation=True)
print(f"blender-render-seconds {time.perf_counter() - start:.3f}")
