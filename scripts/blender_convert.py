# Converts a BVH file with Blender into the scene formats fatgraph reads, for
# the tests that check those readers against a real exporter:
#
#   blender -b --factory-startup --python scripts/blender_convert.py -- \
#       IN.bvh METRES_PER_UNIT OUT.fbx|OUT.glb|OUT.gltf|OUT-zup.fbx|OUT-m.fbx ...
#
# METRES_PER_UNIT is the BVH's unit (fatgraph's `info` tells it), so that the
# exported files are in real metres. Each output's name picks the export:
#   *.glb / *.gltf   glTF 2.0 (binary / JSON with its buffer embedded)
#   *-zup.fbx        FBX with Z up, -Y forward (as 3ds Max writes them)
#   *-m.fbx          FBX in metres (UnitScaleFactor 100) rather than centimetres
#   *-bare.fbx       FBX of the armature alone (no skinned mesh: no bind pose)
#   *-rest.fbx       FBX of the armature alone held in its rest pose throughout
#                    (a T-pose file of the rig, for --rest-pose)
#   *.fbx            FBX as Blender writes it by default (Y up, centimetres),
#                    with a small mesh skinned to every bone, as game rigs come
#
# Without a skinned mesh an FBX holds no rest pose that Assimp reads: each
# node holds the pose of the frame it was exported at. The mesh's skin
# clusters hold the bind pose (the armature's rest, which Blender's BVH
# importer makes the BVH's zero pose).
import builtins
import sys

import bpy

# Blender 3.4's BVH importer opens files in mode 'rU', which Python 3.11
# (Debian's Blender uses the system Python) refuses; the mode means 'r'.
_open = builtins.open


def _open_without_universal_newlines(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_without_universal_newlines

argv = sys.argv[sys.argv.index("--") + 1:]
if len(argv) < 3:
    sys.exit("usage: blender -b --python blender_convert.py -- IN.bvh METRES_PER_UNIT OUT...")
source, scale, outputs = argv[0], float(argv[1]), argv[2:]

bpy.ops.wm.read_factory_settings(use_empty=True)
# Every frame keyed: Blender's default FBX export drops keys that its curve
# simplification deems redundant, which moves joints by millimetres. Leaf
# bones ("<bone>_end" at each chain's tip) carry the BVH's End Sites, which
# fatgraph reads back as end sites.
fbx_keys = dict(bake_anim=True, bake_anim_simplify_factor=0.0, add_leaf_bones=True)
bpy.ops.import_anim.bvh(filepath=source, global_scale=scale, update_scene_fps=True,
                        update_scene_duration=True)
armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")


def add_skinned_mesh():
    """A small triangle at each bone's head, weighted wholly to that bone."""
    verts, faces = [], []
    bones = list(armature.data.bones)
    size = 0.01 * max(b.length for b in bones)
    for i, b in enumerate(bones):
        h = b.head_local
        verts += [(h.x, h.y, h.z), (h.x + size, h.y, h.z), (h.x, h.y + size, h.z)]
        faces.append((3 * i, 3 * i + 1, 3 * i + 2))
    mesh = bpy.data.meshes.new("skin")
    mesh.from_pydata(verts, [], faces)
    skin = bpy.data.objects.new("skin", mesh)
    bpy.context.scene.collection.objects.link(skin)
    skin.parent = armature
    for i, b in enumerate(bones):
        skin.vertex_groups.new(name=b.name).add([3 * i, 3 * i + 1, 3 * i + 2], 1.0, "REPLACE")
    skin.modifiers.new("armature", "ARMATURE").object = armature
    return skin


for out in outputs:
    low = out.lower()
    if low.endswith(".glb") or low.endswith(".gltf"):
        bpy.ops.export_scene.gltf(filepath=out, export_format="GLB" if low.endswith(".glb")
                                  else "GLTF_EMBEDDED", export_animations=True)
    elif low.endswith("-zup.fbx"):
        bpy.ops.export_scene.fbx(filepath=out, **fbx_keys, axis_up="Z", axis_forward="-Y")
    elif low.endswith("-m.fbx"):
        bpy.ops.export_scene.fbx(filepath=out, **fbx_keys, apply_unit_scale=True, apply_scale_options="FBX_SCALE_UNITS")
    elif low.endswith("-rest.fbx"):
        armature.data.pose_position = "REST"
        bpy.ops.export_scene.fbx(filepath=out, **fbx_keys)
        armature.data.pose_position = "POSE"
    elif low.endswith("-bare.fbx"):
        bpy.ops.export_scene.fbx(filepath=out, **fbx_keys)
    elif low.endswith(".fbx"):
        skin = add_skinned_mesh()
        bpy.ops.export_scene.fbx(filepath=out, **fbx_keys)
        bpy.data.objects.remove(skin)
    else:
        sys.exit("blender_convert.py: unknown output type: " + out)
