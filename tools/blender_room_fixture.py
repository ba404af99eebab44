"""Builds a small room in Blender (PyPI `bpy`) and exports it with Blender's own glTF exporter
as a .glb: the fixture of lumel's manifest test (crates/lumel-cli/tests/fixtures/blender-room.glb).
A floor, two walls and a pedestal; materials Stone, Plaster, Bronze; a sun and a camera.

    python3 tools/blender_room_fixture.py -- crates/lumel-cli/tests/fixtures/blender-room.glb

(bpy 5.0.1 made the committed file.)"""
import bpy, sys
out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
def mat(name, rgb):
    m = bpy.data.materials.new(name); m.use_nodes = True
    m.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*rgb, 1.0)
    m.node_tree.nodes["Principled BSDF"].inputs["Roughness"].default_value = 1.0
    return m
stone, plaster, bronze = mat("Stone", (0.45, 0.42, 0.38)), mat("Plaster", (0.8, 0.78, 0.72)), mat("Bronze", (0.5, 0.3, 0.12))
bpy.ops.mesh.primitive_plane_add(size=4, location=(0, 0, 0)); floor = bpy.context.object; floor.name = "Floor"; floor.data.materials.append(stone)
bpy.ops.mesh.primitive_cube_add(size=1, location=(0, 2.05, 1.5)); w = bpy.context.object; w.scale = (4, 0.1, 3); w.name = "BackWall"; w.data.materials.append(plaster)
bpy.ops.mesh.primitive_cube_add(size=1, location=(-2.05, 0, 1.5)); w = bpy.context.object; w.scale = (0.1, 4, 3); w.name = "SideWall"; w.data.materials.append(plaster)
bpy.ops.mesh.primitive_cylinder_add(vertices=16, radius=0.3, depth=1.0, location=(0.3, 0.4, 0.5)); p = bpy.context.object; p.name = "Pedestal"; p.data.materials.append(bronze)
bpy.ops.object.select_all(action='SELECT'); bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
bpy.ops.object.light_add(type='SUN', location=(2, -2, 4)); sun = bpy.context.object; sun.rotation_euler = (0.7, 0.2, 0.5); sun.data.energy = 3.0
bpy.ops.object.camera_add(location=(3.5, -4.0, 2.5)); cam = bpy.context.object; cam.rotation_euler = (1.2, 0, 0.72)
bpy.ops.export_scene.gltf(filepath=out, export_format='GLB', export_lights=True, export_cameras=True, export_apply=True)
