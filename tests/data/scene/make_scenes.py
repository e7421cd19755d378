#!/usr/bin/env python3
"""Writes the small glTF/FBX files the scene reader's tests use (run from
this folder; the outputs are committed). Each is a three-bone chain
(Hips > Spine > Head) under an "Armature" node, keyed at 10 fps, with one
defect or feature per file; scene_reader_test.cpp states what it expects."""
import base64
import json
import math
import struct


def quat_axis_angle(axis, degrees):
    h = math.radians(degrees) / 2
    s = math.sin(h)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(h)]  # glTF: x, y, z, w


def scene(animations, armature_scale=(2.0, 2.0, 2.0), nodes=None):
    """animations: list of (name, [(node, path, times, values)])."""
    blob = b""
    views, accessors = [], []

    def add(values, kind, count, minmax=False):
        nonlocal blob
        data = struct.pack("<%df" % len(values), *values)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        blob += data
        acc = {"bufferView": len(views) - 1, "componentType": 5126, "count": count, "type": kind}
        if minmax:
            acc["min"], acc["max"] = [min(values)], [max(values)]
        accessors.append(acc)
        return len(accessors) - 1

    gl_animations = []
    for name, channels in animations:
        samplers, chans = [], []
        for node, path, times, values in channels:
            inp = add(times, "SCALAR", len(times), minmax=True)
            flat = [c for v in values for c in v]
            out = add(flat, "VEC4" if path == "rotation" else "VEC3", len(values))
            samplers.append({"input": inp, "output": out, "interpolation": "LINEAR"})
            chans.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})
        gl_animations.append({"name": name, "samplers": samplers, "channels": chans})
    if nodes is None:
        nodes = [
            {"name": "Armature", "children": [1], "scale": list(armature_scale)},
            {"name": "Hips", "translation": [0, 0.5, 0], "children": [2]},
            {"name": "Spine", "translation": [0, 0.25, 0], "children": [3]},
            {"name": "Head", "translation": [0, 0.25, 0]},
        ]
    doc = {
        "asset": {"version": "2.0", "generator": "fatgraph tests/data/scene/make_scenes.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "animations": gl_animations,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    if not gl_animations:
        del doc["animations"]
    return doc


TIMES = [0.0, 0.1, 0.2, 0.3]
HIPS_TURN = [quat_axis_angle((0, 1, 0), 30 * k) for k in range(4)]
HIPS_MOVE = [[0.1 * k, 0.5, 0] for k in range(4)]
SPINE_BEND = [quat_axis_angle((1, 0, 0), 10 * k) for k in range(4)]
WALK = ("walk", [(1, "rotation", TIMES, HIPS_TURN), (1, "translation", TIMES, HIPS_MOVE),
                 (2, "rotation", TIMES, SPINE_BEND)])


def write(name, doc):
    with open(name, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


def glb(doc):
    """The same document as a binary glTF, its buffer as the BIN chunk."""
    doc = json.loads(json.dumps(doc))
    uri = doc["buffers"][0].pop("uri")
    blob = base64.b64decode(uri.split(",", 1)[1])
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


write("chain.gltf", scene([WALK]))
write("two_takes.gltf", scene([WALK, ("run", [(1, "rotation", TIMES[:3], HIPS_TURN[:3])])]))
write("uneven_scale.gltf", scene([WALK], armature_scale=(1.0, 2.0, 1.0)))
write("mesh_only.gltf", scene([]))
write("one_node.gltf", scene([("spin", [(0, "rotation", TIMES, HIPS_TURN)])],
                             nodes=[{"name": "Lonely"}]))
write("backwards_time.gltf", scene([("walk", [(1, "rotation", [0.0, 0.2, 0.1, 0.3], HIPS_TURN),
                                              (2, "rotation", TIMES, SPINE_BEND)])]))
nan = [list(q) for q in HIPS_TURN]
nan[2][0] = float("nan")
write("nan_key.gltf", scene([("walk", [(1, "rotation", TIMES, nan), (2, "rotation", TIMES, SPINE_BEND)])]))
whole = glb(scene([WALK]))
with open("chain.glb", "wb") as f:
    f.write(whole)
with open("truncated.glb", "wb") as f:
    f.write(whole[: len(whole) // 2])
with open("garbage.fbx", "wb") as f:
    f.write(b"Kaydara FBX Binary  \x00\x1a\x00" + struct.pack("<I", 7400) + bytes(range(256)) * 3)
with open("empty.fbx", "wb") as f:
    pass
with open("obj_named_fbx.fbx", "w") as f:  # an OBJ mesh under an FBX name
    f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
