# Renders vkmocap's .glb exports in Blender (headless, Cycles on the CPU): all
# the given people at one frame of the video, seen from the video's own camera
# (the export frame's origin, looking down -z, y up) and from a second camera
# above and to the side, each as a PNG with a transparent background.
#   blender -b --factory-startup --python render_animation.py -- \
#       FPS FRAME WIDTH HEIGHT FOCAL_PX OUT_PREFIX A.glb [B.glb ...]
# writes OUT_PREFIX_camera.png and OUT_PREFIX_side.png.
import math
import sys

import bpy
import numpy
from mathutils import Vector

# Debian 12's Blender 3.4 glTF importer says numpy.bool, which numpy 1.24 dropped.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
fps, frame, width, height, focal_px, prefix = float(args[0]), int(args[1]), int(args[2]), int(args[3]), float(args[4]), args[5]
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = max(1, round(fps))
scene.render.fps_base = scene.render.fps / fps
for path in args[6:]:
    before = set(scene.objects)
    bpy.ops.import_scene.gltf(filepath=path)
    added = [o for o in scene.objects if o not in before]
    # A person not seen at this frame is not drawn (Blender would hold their first or last pose).
    ranges = [o.animation_data.action.frame_range for o in added if o.animation_data and o.animation_data.action]
    if ranges and not any(a - 0.5 <= frame <= b + 0.5 for a, b in ranges):
        for o in added:
            o.hide_render = True
scene.frame_set(frame)

# Blender's frame is z up: the export frame's (x, y, z) is Blender's (x, -z, y).
camera_data = bpy.data.cameras.new("video")
camera_data.sensor_fit = "HORIZONTAL"
camera_data.sensor_width = 36.0
camera_data.lens = focal_px * 36.0 / width
camera = bpy.data.objects.new("video", camera_data)
camera.rotation_euler = (math.pi / 2, 0, 0)  # looking down the export frame's -z, its y up
scene.collection.objects.link(camera)

light_data = bpy.data.lights.new("sun", "SUN")
light_data.energy = 3.0
light = bpy.data.objects.new("sun", light_data)
light.rotation_euler = (math.radians(50), math.radians(10), math.radians(30))
scene.collection.objects.link(light)
world = bpy.data.worlds.new("world")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs[1].default_value = 0.6
scene.world = world

material = bpy.data.materials.new("body")
material.use_nodes = True
material.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.35, 0.6, 0.75, 1)
meshes = [o for o in scene.objects if o.type == "MESH"]
for o in meshes:
    o.data.materials.clear()
    o.data.materials.append(material)

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 16
scene.cycles.use_denoising = False  # Debian builds Cycles without OpenImageDenoise
scene.render.film_transparent = True
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGBA"
scene.camera = camera
scene.render.filepath = prefix + "_camera.png"
bpy.ops.render.render(write_still=True)

# The side view: every person in 3D, from above and to the right of the crowd's centre.
centre = Vector((0, 0, 0))
bones = []
for o in scene.objects:
    if o.type == "ARMATURE" and not o.hide_render:
        for b in o.pose.bones:
            bones.append(o.matrix_world @ b.head)
for b in bones:
    centre += b / len(bones)
spread = max((b - centre).length for b in bones)
side = bpy.data.objects.new("side", bpy.data.cameras.new("side"))
side.data.lens = 35
side.location = centre + Vector((1.6 * spread + 3, -0.3 * spread - 1, 1.0 * spread + 2))
direction = centre - side.location
side.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
scene.collection.objects.link(side)
scene.camera = side
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.filepath = prefix + "_side.png"
bpy.ops.render.render(write_still=True)
print("vkmocap: rendered", prefix + "_camera.png", prefix + "_side.png")
