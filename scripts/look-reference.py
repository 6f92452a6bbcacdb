"""The look reference: renders the bundled head (or any GLB of ours) in
Blender Cycles, path traced with subsurface skin, under the same camera,
pose, expression and light preset as `headmotion still`, as the standard
our real-time shading is judged against by eye (docs/look.md).

    blender -b --factory-startup --python scripts/look-reference.py -- \\
        HEAD.glb OUT.png SIZE PRESET CAMERA_YAW CAMERA_PITCH PITCH,YAW,ROLL \\
        [NAME=WEIGHT,...] [SAMPLES] [LEFT,TOP,RIGHT,BOTTOM]

The last argument, when given, renders only that region of the frame
(fractions of its width and height from the top left) and writes it
cropped: a close look at the mouth or an eye at a high SIZE in a minute.

PRESET is one of portrait, studio, soft, dramatic, rim (the directions and
colours are those of src/render/light.rs, in camera space, turned with the
camera). Weights name the head's own shape keys (the 46 canonical names).
SAMPLES defaults to 48 (a 512x512 frame takes a few minutes on two CPU
cores; the denoiser is not available in Debian's build).

The lights: each of our directional lights becomes a sun lamp of a few
degrees' size, its strength pi times our intensity (a sun of strength S
gives a white diffuse surface facing it radiance S / pi, ours gives it the
intensity); the sky/ground ambient term becomes the world colour, a
vertical gradient between the two.
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "blender"))

import bpy  # noqa: E402
from mathutils import Matrix, Vector  # noqa: E402
from common import C, args, import_glb, pose_matrix, set_head_rotation  # noqa: E402

# Camera-space lights of src/render/light.rs: (direction toward the light,
# colour times intensity) for key, fill and rim; then sky and ground.
PRESETS = {
    "portrait": ([(-0.5090, 0.5090, 0.6941), (1.00, 0.95, 0.88)],
                 [(0.8052, 0.0537, 0.5905), (0.38, 0.44, 0.55)],
                 [(0.3420, 0.4397, -0.8305), (0.55, 0.60, 0.70)],
                 (0.20, 0.21, 0.24), (0.10, 0.08, 0.07)),
    "studio": ([(-0.58, 0.57, 0.58), (1.05, 1.02, 0.98)],
               [(0.75, 0.1, 0.65), (0.45, 0.45, 0.46)],
               [(0.45, 0.55, -0.70), (1.1, 1.1, 1.1)],
               (0.16, 0.16, 0.17), (0.07, 0.07, 0.07)),
    "soft": ([(-0.2, 0.85, 0.5), (0.55, 0.57, 0.60)],
             [(0.1, -0.1, 1.0), (0.32, 0.32, 0.33)],
             [(0.0, 0.5, -0.85), (0.25, 0.27, 0.30)],
             (0.42, 0.44, 0.48), (0.20, 0.19, 0.18)),
    "dramatic": ([(-0.97, 0.22, 0.08), (1.35, 1.20, 1.00)],
                 [(0.7, 0.0, 0.7), (0.04, 0.045, 0.06)],
                 [(0.8, 0.3, -0.5), (0.35, 0.40, 0.50)],
                 (0.035, 0.037, 0.042), (0.015, 0.013, 0.012)),
    "rim": ([(-0.75, 0.35, -0.56), (0.9, 0.95, 1.05)],
            [(0.0, 0.1, 1.0), (0.10, 0.10, 0.11)],
            [(0.75, 0.35, -0.56), (1.9, 2.0, 2.2)],
            (0.05, 0.05, 0.06), (0.02, 0.02, 0.02)),
}

# Surface by part: roughness, subsurface weight, specular.
SURFACES = {
    "Skin": (0.5, 0.12, 0.4),
    "Mouth": (0.3, 0.1, 0.5),
    "Teeth": (0.3, 0.05, 0.5),
    "Lashes": (0.6, 0.0, 0.2),
    "Eye_L": (0.03, 0.0, 0.5),
    "Eye_R": (0.03, 0.0, 0.5),
}

a = args()
head, out, size, preset = a[0], a[1], int(a[2]), a[3]
camera_yaw, camera_pitch = float(a[4]), float(a[5])
pitch, yaw, roll = (float(v) for v in a[6].split(","))
weights = {}
if len(a) > 7 and a[7]:
    for pair in a[7].split(","):
        name, value = pair.split("=")
        weights[name] = float(value)
samples = int(a[8]) if len(a) > 8 and a[8] else 48
region = [float(v) for v in a[9].split(",")] if len(a) > 9 else None

import_glb(head)
scene = bpy.context.scene
camera = next(o for o in bpy.data.objects if o.type == "CAMERA")
scene.camera = camera

# The pose and the expression.
set_head_rotation(pose_matrix(pitch, yaw, roll))
for o in bpy.data.objects:
    keys = o.data.shape_keys if o.type == "MESH" else None
    if keys is None:
        continue
    for name, value in weights.items():
        if name in keys.key_blocks:
            keys.key_blocks[name].value = value


def to_blender(v):
    return C @ Vector(v)


# The camera orbited about the middle of the head's box, as
# `--camera-yaw` and `--camera-pitch` do: the parts that turn with the head
# and the skin that mostly does (above the middle of the neck's blend,
# 9 cm below the origin; Blender's z is glTF's y).
bpy.context.view_layer.update()
points = []
for o in bpy.data.objects:
    if o.type != "MESH":
        continue
    for v in o.data.vertices:
        p = o.matrix_world @ v.co
        if o.name != "Skin" or p.z > -0.09:
            points.append(p)
lo = Vector([min(p[i] for p in points) for i in range(3)])
hi = Vector([max(p[i] for p in points) for i in range(3)])
target = (lo + hi) / 2
turn = (C @ (Matrix.Rotation(math.radians(camera_yaw), 3, "Y")
             @ Matrix.Rotation(math.radians(-camera_pitch), 3, "X")) @ C.transposed())
world_camera = camera.matrix_world.copy()
position = target + turn @ (world_camera.translation - target)
rotation = turn @ world_camera.to_3x3()
camera.matrix_world = Matrix.Translation(position) @ rotation.to_4x4()
camera_rotation = rotation

# Lights, in camera space turned with the camera into Blender's world.
key, fill, rim, sky, ground = PRESETS[preset]
for name, (direction, colour) in (("key", key), ("fill", fill), ("rim", rim)):
    strength = max(colour)
    if strength <= 0:
        continue
    lamp = bpy.data.lights.new(name, "SUN")
    lamp.color = [c / strength for c in colour]
    # Our rim term is half the light's colour on grazing silhouettes.
    lamp.energy = math.pi * strength * (0.5 if name == "rim" else 1.0)
    lamp.angle = math.radians(8 if name == "key" else 20)
    obj = bpy.data.objects.new(name, lamp)
    scene.collection.objects.link(obj)
    toward = camera_rotation @ to_blender(direction).normalized()
    # A sun shines along its local -Z.
    obj.rotation_euler = toward.to_track_quat("Z", "Y").to_euler()

world = bpy.data.worlds.new("ambient")
scene.world = world
world.use_nodes = True
nodes, links = world.node_tree.nodes, world.node_tree.links
background = nodes["Background"]
# The world's light: ground below the horizon blending to sky above (the
# direction's height, -1..1, mapped to 0..1).
coord = nodes.new("ShaderNodeTexCoord")
sep = nodes.new("ShaderNodeSeparateXYZ")
ramp = nodes.new("ShaderNodeMapRange")
ramp.inputs["From Min"].default_value = -1.0
mix = nodes.new("ShaderNodeMixRGB")
links.new(coord.outputs["Generated"], sep.inputs[0])
links.new(sep.outputs["Z"], ramp.inputs["Value"])
links.new(ramp.outputs["Result"], mix.inputs["Fac"])
mix.inputs["Color1"].default_value = (*ground, 1)
mix.inputs["Color2"].default_value = (*sky, 1)
links.new(mix.outputs["Color"], background.inputs["Color"])
# What the camera sees behind the head: our default background, #282c34.
backdrop = nodes.new("ShaderNodeBackground")
backdrop.inputs["Color"].default_value = (0.0213, 0.0253, 0.0343, 1)
path = nodes.new("ShaderNodeLightPath")
choose = nodes.new("ShaderNodeMixShader")
links.new(path.outputs["Is Camera Ray"], choose.inputs["Fac"])
links.new(background.outputs["Background"], choose.inputs[1])
links.new(backdrop.outputs["Background"], choose.inputs[2])
links.new(choose.outputs["Shader"], nodes["World Output"].inputs["Surface"])

# Materials: the vertex colours (linear) as base and subsurface colour.
for o in bpy.data.objects:
    if o.type != "MESH":
        continue
    rough, subsurface, specular = SURFACES.get(o.name, (0.5, 0.0, 0.5))
    mat = bpy.data.materials.new(o.name + "-reference")
    mat.use_nodes = True
    tree = mat.node_tree
    bsdf = tree.nodes["Principled BSDF"]
    attr = tree.nodes.new("ShaderNodeVertexColor")
    if o.data.color_attributes:
        attr.layer_name = o.data.color_attributes[0].name
    tree.links.new(attr.outputs["Color"], bsdf.inputs["Base Color"])
    tree.links.new(attr.outputs["Color"], bsdf.inputs["Subsurface Color"])
    bsdf.inputs["Roughness"].default_value = rough
    bsdf.inputs["Specular"].default_value = specular
    bsdf.inputs["Subsurface"].default_value = subsurface
    # Scattering distances in metres: red goes furthest in skin.
    bsdf.inputs["Subsurface Radius"].default_value = (0.0036, 0.0014, 0.0008)
    o.data.materials.clear()
    o.data.materials.append(mat)

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = samples
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 6
scene.render.film_transparent = False
scene.render.resolution_x = size
scene.render.resolution_y = size
scene.render.resolution_percentage = 100
scene.view_settings.view_transform = "Standard"
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGB"
if region is not None:
    # Blender's border counts up from the bottom.
    left, top, right, bottom = region
    scene.render.use_border = True
    scene.render.use_crop_to_border = True
    scene.render.border_min_x, scene.render.border_max_x = left, right
    scene.render.border_min_y, scene.render.border_max_y = 1 - bottom, 1 - top
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
