# Run by Blender (blender -b --factory-startup --python blender_joints.py -- FPS OUT.json FILE [FILE ...]):
# imports each .glb / .bvh / .fbx into an empty scene and writes, for every
# frame of its animation, every bone's head in world space, converted back
# from Blender's z-up frame to the y-up export frame ((x, y, z) -> (x, z, -y)),
# keyed by the source frame (scene frame - 1 + the file's first frame).
import builtins
import json
import sys

import bpy
import numpy

# Debian 12's Blender 3.4 on Python 3.11 and numpy 1.24: its glTF importer says
# numpy.bool and its BVH importer opens files in mode 'rU'; both are gone.
if not hasattr(numpy, "bool"):
    numpy.bool = bool
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", "") if isinstance(mode, str) else mode, *args, **kwargs)


builtins.open = _open_without_u

args = sys.argv[sys.argv.index("--") + 1:]
fps, out_path, files = float(args[0]), args[1], args[2:]
result = {}
for path in files:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = max(1, round(fps))
    scene.render.fps_base = scene.render.fps / fps
    if path.endswith(".glb"):
        bpy.ops.import_scene.gltf(filepath=path)
    elif path.endswith(".bvh"):
        bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=False, update_scene_duration=True)
    else:
        bpy.ops.import_scene.fbx(filepath=path, anim_offset=0)  # keep the file's frame numbers
    armature = next(o for o in scene.objects if o.type == "ARMATURE")
    action = armature.animation_data.action
    first, last = (int(round(f)) for f in action.frame_range)
    frames = {}
    for f in range(first, last + 1):
        scene.frame_set(f)
        heads = {}
        for bone in armature.pose.bones:
            h = armature.matrix_world @ bone.head
            heads[bone.name] = [h.x, h.z, -h.y]
        frames[f] = heads
    result[path] = {"first": first, "last": last, "frames": frames,
                    "meshes": [o.name for o in scene.objects if o.type == "MESH"]}
with _open(out_path, "w") as out:
    json.dump(result, out)
