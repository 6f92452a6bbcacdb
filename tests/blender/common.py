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


def pivot():
    return bpy.data.objects["HeadPivot"]
