"""Imports the `headmotion export --head` GLB of a skinned rig (the column
of tests/common `skinned_column`: Hips > Neck > Head, the head joint 0.2 m
up and the neck 0.1 m up) and checks it against the track CSV `headmotion
synth` wrote for the same audio, seed and rate (24 fps, so track row k is
Blender frame k):
- the armature's action keys the rotation of the `Head` bone and of no
  other bone (not `Neck`, where an older export turned the rig);
- at sampled frames the head bone's world rotation from its rest pose
  matches the track's pose (the documented convention, built here) within
  0.01 degrees.

    blender -b --factory-startup --python skinned.py -- EXPORT.glb TRACK.csv

Prints one line per failure, then `checked N frames: OK` or exits 1."""
import csv
import os
import re
import sys
from math import degrees

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402
from common import args, import_glb, pose_matrix  # noqa: E402

TOLERANCE_DEG = 0.01

glb, track_csv = args()
import_glb(glb)
scene = bpy.context.scene
assert scene.render.fps == 24 and scene.render.fps_base == 1.0
rows = list(csv.DictReader(open(track_csv)))
arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
failures = []

keyed = set()
for action in bpy.data.actions:
    for fc in action.fcurves:
        m = re.match(r'pose\.bones\["(.+)"\]\.rotation_(quaternion|euler)', fc.data_path)
        if m:
            keyed.add(m.group(1))
print("bones with rotation keys:", sorted(keyed))
if keyed != {"Head"}:
    failures.append(f"rotation keys on {sorted(keyed)}, expected only Head")

pb = arm.pose.bones["Head"]
frames = sorted(set(list(range(0, len(rows), max(1, len(rows) // 25))) + [len(rows) - 1]))
worst = biggest = 0.0
for k in frames:
    scene.frame_set(k)
    world = (arm.matrix_world @ pb.matrix @ pb.bone.matrix_local.inverted()).to_quaternion()
    row = rows[k]
    want = pose_matrix(float(row["pitch_deg"]), float(row["yaw_deg"]),
                       float(row["roll_deg"])).to_quaternion()
    err = degrees(world.rotation_difference(want).angle)
    worst = max(worst, err)
    biggest = max(biggest, degrees(want.angle))
    if err > TOLERANCE_DEG:
        failures.append(f"frame {k}: head rotation off by {err:.4f} degrees")
# The rotation turns the head about the Head joint, 0.2 m up (Blender's z).
head = (arm.matrix_world @ pb.head)
if abs(head.z - 0.2) > 1e-4 or abs(head.x) > 1e-4 or abs(head.y) > 1e-4:
    failures.append(f"the Head joint is at {tuple(head)}, expected (0, 0, 0.2)")
for f in failures[:20]:
    print("FAIL", f)
if failures:
    sys.exit(1)
print(f"worst head rotation error {worst:.6f} degrees (largest turn checked {biggest:.2f} degrees)")
if biggest < 1.0:
    print("FAIL the track barely turns the head; the check would prove nothing")
    sys.exit(1)
print(f"checked {len(frames)} frames: OK")
