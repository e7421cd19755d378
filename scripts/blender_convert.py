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
#   *.fbx            FBX as Blender writes it by default (Y up, centimetres)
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
# simplification deems redundant, which moves joints by millimetres.
fbx_keys = dict(bake_anim=True, bake_anim_simplify_factor=0.0, add_leaf_bones=False)
bpy.ops.import_anim.bvh(filepath=source, global_scale=scale, update_scene_fps=True,
                        update_scene_duration=True)
for out in outputs:
    low = out.lower()
    if low.endswith(".glb") or low.endswith(".gltf"):
        bpy.ops.export_scene.gltf(filepath=out, export_format="GLB" if low.endswith(".glb")
                                  else "GLTF_EMBEDDED", export_animations=True)
    elif low.endswith("-zup.fbx"):
        bpy.ops.export_scene.fbx(filepath=out, **fbx_keys, axis_up="Z", axis_forward="-Y")
    elif low.endswith("-m.fbx"):
        bpy.ops.export_scene.fbx(filepath=out, **fbx_keys, apply_unit_scale=True, apply_scale_options="FBX_SCALE_UNITS")
    elif low.endswith(".fbx"):
        bpy.ops.export_scene.fbx(filepath=out, **fbx_keys)
    else:
        sys.exit("blender_convert.py: unknown output type: " + out)
