"""Installs the headmotion add-on from its zip, builds a rig of its own (a
mesh with ARKit-named shape keys spelled several ways, an armature with a
`Head` bone standing up the Z axis and two eye bones under it), runs
`bpy.ops.headmotion.animate` on a WAV and checks every frame against the
track CSV `headmotion synth` wrote for the same audio, seed and rate:
shape keys within 1e-4 of the documented name rule applied to the track's
canonical weights, the head bone's world rotation within 0.05 degrees of
R = Ry(yaw) Rx(pitch) Rz(roll) carried into Blender's axes, the eyes'
within 0.05 degrees of the head's turn composed with the gaze. Also checks
that a missing audio file is reported, not raised as a traceback.

    blender -b --factory-startup --python addon.py -- ADDON.zip BINARY AUDIO TRACK.csv

Prints one line per failure, then `checked N frames: OK`, or exits 1."""
import csv
import os
import sys
from math import degrees

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402
from common import C, args, pose_matrix  # noqa: E402
from mathutils import Matrix  # noqa: E402

zip_path, binary, audio, track_csv = args()

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="headmotion_blender")
assert hasattr(bpy.ops.headmotion, "animate"), "the add-on did not register its operator"

scene = bpy.context.scene
scene.render.fps = 24
scene.render.fps_base = 1.001

# The rig: shape-key name -> the canonical shapes whose mean drives it
# (DESIGN.md: fold the prefix, case and side suffix; ARKit names map
# through the ARKit table).
SHAPES = {
    "jawOpen": ["AU26_JawDrop"],
    "eyeBlinkLeft": ["AU45_Blink_L"],
    "EyeBlink_R": ["AU45_Blink_R"],
    "browInnerUp": ["AU1_InnerBrowRaiser_L", "AU1_InnerBrowRaiser_R"],
    "mouthSmile_L": ["AU12_LipCornerPuller_L"],
    "blendShape1.mouthFunnel": ["AU22_LipFunneler"],
    "Face.mouthpucker": ["AU18_LipPucker"],
    "notAShape": [],
}
mesh = bpy.data.meshes.new("Face")
mesh.from_pydata([(0, 0, 0), (1, 0, 0), (0, 0, 1)], [], [(0, 1, 2)])
face = bpy.data.objects.new("Face", mesh)
scene.collection.objects.link(face)
face.shape_key_add(name="Basis")
for name in SHAPES:
    face.shape_key_add(name=name)

arm_data = bpy.data.armatures.new("Rig")
arm = bpy.data.objects.new("Rig", arm_data)
scene.collection.objects.link(arm)
bpy.context.view_layer.objects.active = arm
bpy.ops.object.mode_set(mode="EDIT")
neck = arm_data.edit_bones.new("Neck")
neck.head, neck.tail = (0, 0, 1.4), (0, 0, 1.5)
head = arm_data.edit_bones.new("Head")
head.head, head.tail = (0, 0, 1.5), (0, 0.02, 1.7)
head.roll = 0.3
head.parent = neck
eyes = {}
for name, x in (("LeftEye", 0.03), ("RightEye", -0.03)):
    e = arm_data.edit_bones.new(name)
    e.head, e.tail = (x, -0.08, 1.6), (x, -0.1, 1.6)
    e.parent = head
    eyes[name] = x
bpy.ops.object.mode_set(mode="OBJECT")
face.parent = arm

# A missing file is an error report, not a traceback.
try:
    bpy.ops.headmotion.animate(filepath="/nonexistent/speech.wav", binary=binary)
    sys.exit("FAIL: a missing audio file was not reported")
except RuntimeError as e:
    assert "no such audio file" in str(e), str(e)
    print("missing audio reported:", str(e).strip())

bpy.context.view_layer.objects.active = arm
result = bpy.ops.headmotion.animate(filepath=audio, binary=binary)
assert result == {"FINISHED"}, result
strips = scene.sequence_editor.sequences
assert strips["headmotion audio"].frame_start == 1, "the sound strip is not at frame 1"

rows = list(csv.DictReader(open(track_csv)))
keys = face.data.shape_keys.key_blocks
pb = arm.pose.bones


def world_turn(bone):
    """The bone's rotation from its rest pose, world axes (3x3)."""
    return (arm.matrix_world @ bone.matrix @ bone.bone.matrix_local.inverted()).to_3x3()


def angle(a, b):
    """Degrees between two rotations (3x3): |A - B|_F = 2 sqrt(2) sin(angle / 2).
    Precise for small angles in single precision, where the acos of a
    quaternion difference cannot tell 0.03 degrees from none."""
    from math import asin, sqrt
    f = sqrt(sum((a[i][j] - b[i][j]) ** 2 for i in range(3) for j in range(3)))
    return degrees(2 * asin(min(1.0, f / (2 * sqrt(2)))))


def gaze_matrix(yaw, pitch):
    from math import radians
    g = Matrix.Rotation(radians(yaw), 3, "Y") @ Matrix.Rotation(radians(-pitch), 3, "X")
    return C @ g @ C.transposed()


failures = []
worst = [0.0, 0.0, 0.0]
for k, row in enumerate(rows):
    scene.frame_set(1 + k)
    for name, sources in SHAPES.items():
        want = sum(float(row[s]) for s in sources) / len(sources) if sources else 0.0
        got = keys[name].value
        worst[0] = max(worst[0], abs(got - want))
        if abs(got - want) > 1e-4:
            failures.append(f"frame {1 + k}: {name} is {got:.6f}, want {want:.6f}")
    turn = pose_matrix(float(row["pitch_deg"]), float(row["yaw_deg"]), float(row["roll_deg"]))
    err = angle(world_turn(pb["Head"]), turn)
    worst[1] = max(worst[1], err)
    if err > 0.05:
        failures.append(f"frame {1 + k}: head rotation off by {err:.4f} degrees")
    eye_turn = turn @ gaze_matrix(float(row["gaze_yaw_deg"]), float(row["gaze_pitch_deg"]))
    for name in eyes:
        err = angle(world_turn(pb[name]), eye_turn)
        worst[2] = max(worst[2], err)
        if err > 0.05:
            failures.append(f"frame {1 + k}: {name} rotation off by {err:.4f} degrees")
for f in failures[:20]:
    print("FAIL", f)
if failures:
    sys.exit(1)
print(f"worst: weight {worst[0]:.2e}, head {worst[1]:.2e} degrees, eyes {worst[2]:.2e} degrees")
print(f"checked {len(rows)} frames: OK")
