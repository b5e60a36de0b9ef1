# Blender Cycles as a peer of `hogel run` with method "direct": the same mesh, fitted the same way,
# one perspective camera per hogel at the hogel's centre with the printer's field of view, one
# sample per pixel, direct light only, no shadows, no denoising (hogel's shading has none of
# these either), one LZW TIFF per hogel.
#
#   blender -b --factory-startup --python blender_direct.py -- MESH CX CY CZ RADIUS NX NY PITCH \
#       FOVX FOVY WIDTH HEIGHT THREADS OUTDIR
#
# Coordinates: hogel reads glTF as it is (y up, the viewer at +z); Blender's glTF importer turns
# y-up into z-up, (x, y, z) -> (x, -z, y). Everything below is placed in Blender's frame through
# that same map, so the cameras see what hogel's lines see. A hogel's lines run both ways through
# the plate; for a scene behind the plate (the bench's) the camera looks into the scene, towards
# hogel's -z, and sees the hogel image point-mirrored, at the same cost.
#
# Prints one line per written frame, "frame N done T" with T from time.perf_counter(), so the
# driver can time the frames after the first (the first includes the BVH build).
import math
import sys
import time

import bpy
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1:]
mesh = args[0]
center = [float(v) for v in args[1:4]]
radius = float(args[4])
nx, ny = int(args[5]), int(args[6])
pitch = float(args[7])
fov_x, fov_y = float(args[8]), float(args[9])
width, height = int(args[10]), int(args[11])
threads = int(args[12])
out_dir = args[13]


def to_blender(p):
    return Vector((p[0], -p[2], p[1]))


scene = bpy.context.scene
for obj in list(scene.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
# Debian 12's Blender 3.4 glTF importer still uses numpy's `bool` alias, which its numpy 1.24 no
# longer has; give it back (it is the builtin) so the importer runs.
import numpy
if not hasattr(numpy, "bool"):
    numpy.bool = bool
bpy.ops.import_scene.gltf(filepath=mesh)
meshes = [o for o in scene.objects if o.type == "MESH"]

# hogel's fit: the bounding box's centre to `center`, its half diagonal to `radius`.
bpy.context.view_layer.update()
lo = Vector((math.inf,) * 3)
hi = Vector((-math.inf,) * 3)
for o in meshes:
    for v in o.data.vertices:
        w = o.matrix_world @ v.co
        lo = Vector(map(min, lo, w))
        hi = Vector(map(max, hi, w))
box_center = (lo + hi) / 2
scale = radius / ((hi - lo).length / 2)
root = bpy.data.objects.new("fit", None)
scene.collection.objects.link(root)
for o in scene.objects:
    if o.parent is None and o is not root:
        o.parent = root
root.scale = (scale,) * 3
root.location = to_blender(center) - scale * box_center

# hogel's default lights: directional, no shadows. Its ambient term (a fraction of the albedo)
# has no Cycles counterpart that costs nothing, so it is left out.
for direction, color, strength in (((-0.5, 0.7, 1.0), (1.0, 0.97, 0.92), 0.85),
                                   ((0.6, -0.2, 0.8), (0.8, 0.85, 1.0), 0.3)):
    light = bpy.data.lights.new("sun", "SUN")
    light.color = color
    light.energy = strength * math.pi
    light.cycles.cast_shadow = False
    obj = bpy.data.objects.new("sun", light)
    scene.collection.objects.link(obj)
    obj.rotation_euler = (-to_blender(direction)).to_track_quat("-Z", "Y").to_euler()
world = bpy.data.worlds.new("world")
world.color = (0.0, 0.0, 0.0)  # black: no background light to sample (hogel has none)
scene.world = world

camera = bpy.data.cameras.new("hogel")
camera.sensor_fit = "HORIZONTAL"
camera.angle_x = math.radians(fov_x)
camera.clip_start = 1e-3
camera.clip_end = 1e6
cam = bpy.data.objects.new("hogel", camera)
scene.collection.objects.link(cam)
scene.camera = cam
cam.rotation_euler = (math.radians(90), 0, 0)  # local -z onto Blender's +y: hogel's -z

r = scene.render
r.engine = "CYCLES"
r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
# Non-square pixels in window coordinates, as the printer's: tan(fovy/2) / tan(fovx/2).
aspect = (math.tan(math.radians(fov_y) / 2) / math.tan(math.radians(fov_x) / 2)) * width / height
r.pixel_aspect_x, r.pixel_aspect_y = 1.0, aspect
r.threads_mode = "FIXED"
r.threads = threads
r.use_persistent_data = True
r.image_settings.file_format = "TIFF"
r.image_settings.color_mode = "RGB"
r.image_settings.color_depth = "8"
r.image_settings.tiff_codec = "LZW"
c = scene.cycles
c.device = "CPU"
c.samples = 1
c.use_adaptive_sampling = False
c.use_denoising = False
c.max_bounces = 0
c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = c.volume_bounces = 0
c.transparent_max_bounces = 0
c.pixel_filter_type = "BOX"
c.filter_width = 1.0
c.seed = 0

# One frame per hogel, the camera keyed at each hogel centre (row-major, row 0 at the top).
scene.frame_start, scene.frame_end = 1, nx * ny
for row in range(ny):
    for col in range(nx):
        frame = 1 + row * nx + col
        x = (col + 0.5 - nx / 2) * pitch
        y = (ny / 2 - row - 0.5) * pitch
        cam.location = to_blender((x, y, 0.0))
        cam.keyframe_insert("location", frame=frame)
for fc in cam.animation_data.action.fcurves:
    for k in fc.keyframe_points:
        k.interpolation = "CONSTANT"
r.filepath = out_dir.rstrip("/") + "/hogel_"


def done(scene_, *_):
    print(f"frame {scene_.frame_current} done {time.perf_counter():.6f}", flush=True)


bpy.app.handlers.render_write.append(done)  # after the frame's file is written
bpy.ops.render.render(animation=True)
