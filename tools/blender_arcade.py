"""Builds an arcade in Blender (PyPI `bpy`) and exports it with Blender's own glTF exporter as
a .glb: the fixture of lumel's scene-keeping tests
(crates/lumel-cli/tests/fixtures/arcade.glb).

Nine named objects as a user's level has them: `ground`, `column0`–`column5`, `lintel` and
`wall`. The six columns are linked duplicates of one mesh (`Column`, so glTF instances of
one mesh) and children of an empty `colonnade` that is turned and moved, so their transforms
are relative; the lintel is a child of the colonnade too. Objects carry custom properties
(glTF extras). A low sun behind the half-wall puts columns 0–2 in its shadow and leaves 3–5
lit; two point lights and a camera complete it.

    python3 tools/blender_arcade.py -- crates/lumel-cli/tests/fixtures/arcade.glb

(bpy 5.0.1 made the committed file.)"""
import math
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
r = math.radians


def material(name, rgb):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = 1.0
    return m


stone = material("Stone", (0.65, 0.6, 0.5))
plaster = material("Plaster", (0.75, 0.72, 0.68))

bpy.ops.mesh.primitive_plane_add(size=1, location=(0, 0, 0))
ground = bpy.context.object
ground.name, ground.data.name = "ground", "Ground"
ground.scale = (12.0, 10.0, 1.0)
ground.data.materials.append(plaster)
ground["surface"] = "gravel"

bpy.ops.object.empty_add(location=(0.5, -0.5, 0.0), rotation=(0, 0, r(10)))
colonnade = bpy.context.object
colonnade.name = "colonnade"

bpy.ops.mesh.primitive_cylinder_add(vertices=12, radius=0.25, depth=3.0, location=(0, 0, 0))
column_mesh = bpy.context.object.data
column_mesh.name = "Column"
column_mesh.materials.append(stone)
bpy.data.objects.remove(bpy.context.object)
for i in range(6):
    o = bpy.data.objects.new(f"column{i}", column_mesh)
    bpy.context.scene.collection.objects.link(o)
    o.parent = colonnade
    o.location = (-2.5 + i, 0.0, 1.5)
    o["asset_id"] = f"col-{i}"

bpy.ops.mesh.primitive_cube_add(size=1, location=(0, 0, 3.15))
lintel = bpy.context.object
lintel.name, lintel.data.name = "lintel", "Lintel"
lintel.scale = (5.8, 0.6, 0.3)
lintel.parent = colonnade
lintel.data.materials.append(stone)

bpy.ops.mesh.primitive_cube_add(size=1, location=(-1.5, 2.2, 2.5))
wall = bpy.context.object
wall.name, wall.data.name = "wall", "Wall"
wall.scale = (3.6, 0.3, 5.0)
wall.data.materials.append(plaster)

# The sun shines from +Y, 35° up: the half-wall (x < 0) shades the columns on its side.
bpy.ops.object.light_add(type="SUN", location=(0, 6, 6), rotation=(r(-55), 0, 0))
sun = bpy.context.object
sun.name, sun.data.name = "Sun", "Sun"
sun.data.energy = 3.0


def lamp(name, location, watts):
    bpy.ops.object.light_add(type="POINT", location=location)
    o = bpy.context.object
    o.name = o.data.name = name
    o.data.energy = watts
    o.data.shadow_soft_size = 0.0


lamp("LampWest", (-3.5, -2.0, 2.5), 300.0)
lamp("LampEast", (3.5, -2.5, 2.0), 200.0)

bpy.ops.object.camera_add(location=(0.0, -9.0, 3.2), rotation=(r(82), 0, 0))
cam = bpy.context.object
cam.name = cam.data.name = "Camera"
cam.data.lens = 24.0
bpy.context.scene.render.resolution_x = 320
bpy.context.scene.render.resolution_y = 180

bpy.ops.export_scene.gltf(
    filepath=out,
    export_format="GLB",
    export_lights=True,
    export_cameras=True,
    export_extras=True,
)
