"""Shared by the Blender cross-check scripts (run with Debian's Blender 3.4:
blender -b --factory-startup --python SCRIPT -- ARGS)."""
import sys

import numpy

# Blender 3.4's glTF importer uses numpy.bool, which numpy 1.24 removed.
numpy.bool = bool

import bpy  # noqa: E402
from mathutils import Matrix, Quaternion  # noqa: E402


def args():
    return sys.argv[sys.argv.index("--") + 1:]


def import_glb(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)


# glTF (x, y, z) is Blender (x, -z, y).
C = Matrix(((1, 0, 0), (0, 0, -1), (0, 1, 0)))


def pose_matrix(pitch, yaw, roll):
    """R = Ry(yaw) Rx(pitch) Rz(roll) in the project's (glTF) axes, built
    here from the documented convention, then expressed in Blender's axes:
    C R C^T."""
    from math import radians
    rx = Matrix.Rotation(radians(pitch), 3, "X")
    ry = Matrix.Rotation(radians(yaw), 3, "Y")
    rz = Matrix.Rotation(radians(roll), 3, "Z")
    r = ry @ rx @ rz
    return C @ r @ C.transposed()


def _head_bone():
    """The armature and pose bone of the `HeadPivot` joint (the bundled
    head's skinned neck makes its pivot a bone), or None when `HeadPivot`
    is a plain object."""
    if "HeadPivot" in bpy.data.objects:
        return None
    for o in bpy.data.objects:
        if o.type == "ARMATURE" and "HeadPivot" in o.pose.bones:
            return o, o.pose.bones["HeadPivot"]
    raise KeyError("no HeadPivot object or bone")


def set_head_rotation(matrix):
    """Turns the head about its pivot by `matrix` (3x3, Blender axes)."""
    bone = _head_bone()
    if bone is None:
        p = bpy.data.objects["HeadPivot"]
        p.rotation_mode = "QUATERNION"
        p.rotation_quaternion = matrix.to_quaternion()
        return
    arm, pb = bone
    head = pb.bone.head_local
    pb.matrix = (Matrix.Translation(head) @ matrix.to_4x4() @ Matrix.Translation(-head)
                 @ pb.bone.matrix_local)


def head_world_rotation():
    """The head's rotation from its rest pose, world axes."""
    bone = _head_bone()
    if bone is None:
        return bpy.data.objects["HeadPivot"].matrix_world.to_quaternion()
    arm, pb = bone
    return (arm.matrix_world @ pb.matrix @ pb.bone.matrix_local.inverted()).to_quaternion()
