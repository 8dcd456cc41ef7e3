# Imports a BVH file with Blender's own importer (io_anim_bvh) and prints, for one frame, every
# pose bone: name, world head position and unit direction towards its tail (the End Site, i.e. the
# coil axis). Usage: blender -b --factory-startup --python blender_bvh_check.py -- FILE FRAME
import builtins
import sys

import bpy

argv = sys.argv[sys.argv.index('--') + 1:]
path, frame = argv[0], int(argv[1])
bpy.ops.wm.read_factory_settings(use_empty=True)
# Debian's Blender 3.4.1 importer opens files with mode 'rU', which Python 3.11 rejects.
import io_anim_bvh.import_bvh as importer  # noqa: E402
importer.open = lambda f, mode='r', *a, **k: builtins.open(f, mode.replace('U', ''), *a, **k)
# axis_forward='Y', axis_up='Z' keeps the file's axes (no Y-up conversion), scale 1: millimetres.
bpy.ops.import_anim.bvh(filepath=path, axis_forward='Y', axis_up='Z', global_scale=1.0, frame_start=1,
                        use_fps_scale=False, update_scene_duration=True, rotate_mode='NATIVE')
bpy.context.scene.frame_set(frame + 1)  # BVH frame 0 is scene frame 1
for arm in [o for o in bpy.context.scene.objects if o.type == 'ARMATURE']:
    for pb in arm.pose.bones:
        h = arm.matrix_world @ pb.head
        d = (arm.matrix_world @ pb.tail - h).normalized()
        print('BONE %s %.6f %.6f %.6f %.6f %.6f %.6f' % (pb.name, h.x, h.y, h.z, d.x, d.y, d.z))
