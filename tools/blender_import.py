"""Imports .glb files with Blender's own glTF importer (PyPI `bpy`) as a user does
(File > Import > glTF 2.0, default options) and prints, per file, what Blender made of it as
JSON: each object's name, type, parent, world matrix and UV map names, and the lights.

    python3 tools/blender_import.py a.glb [b.glb ...]

crates/lumel-cli/tests/blender.rs compares an input scene with lumel's bake of it."""
import json
import sys

import bpy

out = {}
for path in sys.argv[1:]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    objects = {}
    for o in bpy.data.objects:
        objects[o.name] = {
            "type": o.type,
            "parent": o.parent.name if o.parent else None,
            "world": [list(row) for row in o.matrix_world],
            "uv_maps": [uv.name for uv in o.data.uv_layers] if o.type == "MESH" else [],
            "mesh": o.data.name if o.type == "MESH" else None,
        }
    out[path] = objects
print("LUMEL_JSON " + json.dumps(out))
