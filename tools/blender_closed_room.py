"""Builds a closed room in Blender (PyPI `bpy`) and exports it with Blender's own glTF exporter
as a .glb: the fixture of lumel's all-bounce accuracy test against Mitsuba 3
(crates/lumel-cli/tests/fixtures/closed-room.glb, reference made by tools/mitsuba_cornell.py
--mode gi-lights).

A 3.6 m × 4 m × 2.6 m room closed on every side (each wall a one-sided plane facing in),
Cornell-style: white walls, floor and ceiling of albedo 0.7, a red left wall and a green right
wall, two white boxes; two point lights under the ceiling and a camera by the front wall, as a
user's level would come from Blender. Nothing else: no area lights, no emission.

    python3 tools/blender_closed_room.py -- crates/lumel-cli/tests/fixtures/closed-room.glb

(bpy 5.0.1 made the committed file.)"""
import math
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)

W, D, H = 3.6, 4.0, 2.6  # x, y, z (Blender is z up)


def material(name, rgb):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = 1.0
    m.use_backface_culling = True  # one-sided: exported with doubleSided false
    return m


white = material("White", (0.7, 0.7, 0.7))
red = material("Red", (0.7, 0.12, 0.1))
green = material("Green", (0.12, 0.6, 0.15))


def wall(name, location, rotation, size, mat):
    bpy.ops.mesh.primitive_plane_add(size=1, location=location, rotation=rotation)
    o = bpy.context.object
    o.name = o.data.name = name
    o.scale = (*size, 1.0)
    o.data.materials.append(mat)


r = math.radians
# A plane faces +Z; each is turned to face into the room.
wall("Floor", (0, 0, 0), (0, 0, 0), (W, D), white)
wall("Ceiling", (0, 0, H), (r(180), 0, 0), (W, D), white)
wall("BackWall", (0, D / 2, H / 2), (r(90), 0, 0), (W, H), white)
wall("FrontWall", (0, -D / 2, H / 2), (r(-90), 0, 0), (W, H), white)
wall("LeftWall", (-W / 2, 0, H / 2), (0, r(90), 0), (H, D), red)
wall("RightWall", (W / 2, 0, H / 2), (0, r(-90), 0), (H, D), green)


def box(name, location, size, turn):
    bpy.ops.mesh.primitive_cube_add(size=1, location=location, rotation=(0, 0, r(turn)))
    o = bpy.context.object
    o.name = o.data.name = name
    o.scale = size
    o.data.materials.append(white)


box("TallBox", (-0.7, 0.8, 0.8), (0.8, 0.8, 1.6), 20)
box("ShortBox", (0.8, -0.2, 0.4), (0.8, 0.8, 0.8), -18)

bpy.ops.object.select_all(action="SELECT")
bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)


def lamp(name, location, watts):
    bpy.ops.object.light_add(type="POINT", location=location)
    o = bpy.context.object
    o.name = o.data.name = name
    o.data.energy = watts
    o.data.shadow_soft_size = 0.0  # a point: the glTF light has no size


lamp("LampLeft", (-0.8, 0.4, H - 0.35), 60.0)
lamp("LampRight", (0.9, -0.6, H - 0.45), 40.0)

bpy.ops.object.camera_add(location=(0.0, -D / 2 + 0.15, 1.3), rotation=(r(88), 0, 0))
cam = bpy.context.object
cam.name = cam.data.name = "Camera"
cam.data.lens = 18.0
cam.data.sensor_width = 36.0
cam.data.sensor_fit = "HORIZONTAL"
bpy.context.scene.render.resolution_x = 256
bpy.context.scene.render.resolution_y = 256

bpy.ops.export_scene.gltf(
    filepath=out, export_format="GLB", export_lights=True, export_cameras=True, export_apply=True
)
