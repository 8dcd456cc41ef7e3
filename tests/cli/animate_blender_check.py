# Imports an animated .glb written by `emalive animate` with Blender's glTF importer (headless)
# and prints what it made: per mesh object "OBJECT name vertices shape_keys", the action frame
# range "RANGE start end fps", and the tongue's vertex 0 evaluated at a frame:
# "VERTEX frame x y z" (Blender axes, metres).
# Usage: blender -b --factory-startup --python animate_blender_check.py -- FILE.glb FRAME
import sys

import bpy
import numpy

# Blender 3.4's glTF importer still uses numpy.bool, which numpy 1.24 (Debian bookworm) removed;
# put the alias back (it always meant the builtin bool).
if "bool" not in numpy.__dict__:
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
path, frame = args[0], int(args[1])
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
scene = bpy.context.scene
for obj in sorted(bpy.data.objects, key=lambda o: o.name):
    if obj.type != "MESH":
        continue
    keys = obj.data.shape_keys
    count = len(keys.key_blocks) - 1 if keys else 0  # minus the Basis
    print("OBJECT", obj.name, len(obj.data.vertices), count)
start, end = None, None
for action in bpy.data.actions:
    a, b = action.frame_range
    start = a if start is None else min(start, a)
    end = b if end is None else max(end, b)
print("RANGE", start, end, scene.render.fps / scene.render.fps_base)
scene.frame_set(frame)
tongue = bpy.data.objects["tongue"]
depsgraph = bpy.context.evaluated_depsgraph_get()
mesh = tongue.evaluated_get(depsgraph).to_mesh()
v = tongue.matrix_world @ mesh.vertices[0].co
print("VERTEX", frame, v.x, v.y, v.z)
