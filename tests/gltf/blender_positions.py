# Imports a glTF file with Blender's own importer and prints where its joints
# are, for the test that checks fatgraph's glTF writer against Blender:
#
#   blender -b --factory-startup --python tests/gltf/blender_positions.py -- \
#       IN.glb FPS EVERY OUT.json
#
# FPS is the clip's frame rate (the scene is set to it before the import, so
# that key k lands on frame k); every EVERY-th frame from the first key to
# the last is sampled. OUT.json holds
#   {"frame_start": F0, "frames": [k, ...], "joints": {NAME: [[x, y, z], ...]}}
# with k counted from the first key (0, EVERY, 2 EVERY, ...) and positions in
# metres in glTF's axes (Y up): for an armature (a skinned file), each pose
# bone's head in the world; for the empties Blender makes of unskinned
# nodes, each object's world position.
import json
import math
import sys

import bpy
import numpy

# Blender 3.4's glTF importer names numpy.bool, an alias NumPy 1.24 (Debian's,
# which Debian's Blender uses) removed; it meant the builtin bool.
if "bool" not in numpy.__dict__:
    numpy.bool = bool

argv = sys.argv[sys.argv.index("--") + 1:]
if len(argv) != 4:
    sys.exit("usage: blender -b --python blender_positions.py -- IN.glb FPS EVERY OUT.json")
source, fps, every, out_path = argv[0], float(argv[1]), int(argv[2]), argv[3]

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
# An integer rate and a base, so that fps / fps_base is the clip's rate.
scene.render.fps = max(1, round(fps))
scene.render.fps_base = scene.render.fps / fps
bpy.ops.import_scene.gltf(filepath=source)

# The importer's frame range of the animation it made.
start, end = math.inf, -math.inf
for action in bpy.data.actions:
    first, last = action.frame_range
    start, end = min(start, first), max(end, last)
if start == math.inf:
    sys.exit("blender_positions.py: the import made no animation")
start, end = int(round(start)), int(round(end))


def gltf_axes(v):
    # Blender is Z up; its glTF importer maps glTF (x, y, z) to (x, -z, y).
    return [v.x, v.z, -v.y]


joints = {}
frames = list(range(0, end - start + 1, every))
for k in frames:
    scene.frame_set(start + k)
    for obj in scene.objects:
        if obj.type == "ARMATURE":
            for bone in obj.pose.bones:
                joints.setdefault(bone.name, []).append(gltf_axes(obj.matrix_world @ bone.head))
        elif obj.type == "EMPTY":
            joints.setdefault(obj.name, []).append(gltf_axes(obj.matrix_world.translation))

with open(out_path, "w") as out:
    json.dump({"frame_start": start, "frames": frames, "joints": joints}, out)
