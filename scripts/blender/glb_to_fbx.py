# Turns vkmocap's .glb exports into .fbx with Blender's own FBX exporter.
# vkmocap runs it headless for `--export fbx` (it is built into the binary);
# by hand:
#   blender -b --factory-startup --python-exit-code 1 --python glb_to_fbx.py -- FPS IN.glb OUT.fbx [IN2.glb OUT2.fbx ...]
# FPS is the video's frame rate: the scene runs at it, so the animation's
# keys land on whole frames.
import sys

import bpy
import numpy

# Debian 12's Blender 3.4 glTF importer still says numpy.bool, which Debian's
# numpy 1.24 no longer has: give it the builtin it meant.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
if len(args) < 3 or len(args) % 2 != 1:
    sys.exit("usage: ... -- FPS IN.glb OUT.fbx [IN.glb OUT.fbx ...]")
fps = float(args[0])
for glb, fbx in zip(args[1::2], args[2::2]):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = max(1, round(fps))
    scene.render.fps_base = scene.render.fps / fps
    bpy.ops.import_scene.gltf(filepath=glb)
    start, end = None, None
    for action in bpy.data.actions:
        a, b = action.frame_range
        start = a if start is None else min(start, a)
        end = b if end is None else max(end, b)
    if start is not None:
        scene.frame_start, scene.frame_end = int(round(start)), int(round(end))
    bpy.ops.export_scene.fbx(filepath=fbx, object_types={"ARMATURE", "MESH"}, add_leaf_bones=False,
                             bake_anim=True, bake_anim_use_all_actions=False, bake_anim_use_nla_strips=False,
                             bake_anim_simplify_factor=0.0)
    print("vkmocap: wrote", fbx)
