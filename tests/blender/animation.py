"""Imports a `headmotion export` GLB and checks it against the track CSV
written by `headmotion synth` for the same audio, seed and rate: at sampled
frames the head's world rotation must match the track's pose (converted
with the documented convention here) within 0.01 degrees and every morph
weight within 1e-4. Exports are made at the scene rate (24 fps), so track
row k is Blender frame k.

    blender -b --factory-startup --python animation.py -- EXPORT.glb TRACK.csv

Prints one line per failure naming the frame and the quantity, then
`checked N frames: OK` or exits 1."""
import os
import sys
import csv
from math import degrees

# Blender does not put the script's folder on the module path.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402
from common import args, head_world_rotation, import_glb, pose_matrix

glb, track_csv = args()
import_glb(glb)
scene = bpy.context.scene
assert scene.render.fps == 24 and scene.render.fps_base == 1.0
rows = list(csv.DictReader(open(track_csv)))
# The mesh that carries all 46 shapes (the skin).
head = next(o for o in bpy.data.objects
            if o.type == "MESH" and o.data.shape_keys
            and "AU26_JawDrop" in o.data.shape_keys.key_blocks
            and len(o.data.shape_keys.key_blocks) > 46)
keys = head.data.shape_keys.key_blocks
failures = []
frames = sorted(set(list(range(0, len(rows), max(1, len(rows) // 25))) + [len(rows) - 1]))
for k in frames:
    row = rows[k]
    scene.frame_set(k)
    world = head_world_rotation()
    want = pose_matrix(float(row["pitch_deg"]), float(row["yaw_deg"]), float(row["roll_deg"])).to_quaternion()
    err = degrees(world.rotation_difference(want).angle)
    if err > 0.01:
        failures.append(f"frame {k}: head rotation off by {err:.4f} degrees")
    for name, value in row.items():
        if name in keys:
            got = keys[name].value
            if abs(got - float(value)) > 1e-4:
                failures.append(f"frame {k}: {name} is {got:.6f}, track says {value}")
for f in failures[:20]:
    print("FAIL", f)
if failures:
    sys.exit(1)
print(f"checked {len(frames)} frames: OK")
