// Reading animated skeletons from interchange scene files: FBX (binary and
// ASCII), glTF 2.0 (.gltf, .glb) and Collada (.dae), through Assimp.
//
// A scene is a tree of nodes, each with a rest transform (translation,
// rotation, scale), and animations ("takes") that key some nodes'
// transforms over time. The skeleton is the smallest subtree that holds every
// node a take animates and every bone a skinned mesh names. Nodes above it,
// and constant nodes at its top with one child (an armature object, a static
// scene root), are folded into the root's world transform, so that a Blender
// export starts at its hips as the BVH it came from does. Mesh-less nodes
// below are joints too (unkeyed fingers), except the tips of chains: an
// unkeyed leaf at a fixed offset named as its parent with "_end" (then
// "_2", "_3"...), which is how our writers and Blender's FBX export write a
// BVH's End Site, is an end site of its parent.
//
// What comes out is a Motion like the BVH reader's: per frame, each joint's
// local rotation (the node's whole rotation, rest included: the skeleton's
// zero-rotation pose is the nodes' identity pose, not the file's rest pose)
// and local translation, sampled at the take's rate. Node scales are folded
// into the offsets below them; they must be uniform, positive and constant
// over the take (fatgraph's skeletons are rigid).
//
// Units and axes: glTF is metres and Y-up; FBX states its unit
// (UnitScaleFactor, centimetres per unit) and its axes (UpAxis, FrontAxis,
// CoordAxis), which are turned to fatgraph's Y-up here; Assimp applies
// Collada's <unit> and <up_axis> to the scene itself. Positions are returned
// in file units and metres_per_unit says what they are, as the ASF reader's
// length unit does; import_motion() converts.
//
// Limits: kMaxSceneJoints joints; frames as import_motion() allows
// resampling (kMaxResampledFrames, kMaxResampledSamples).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg {

inline constexpr int kMaxSceneJoints = 4096;

// Whether the readers of this build take scene files (Assimp was found when
// it was configured). Without it every scene read fails saying so.
bool scene_files_supported();

struct SceneReadOptions {
  // The take to read, by name; empty reads the file's only take (a file of
  // several takes is refused, listing them).
  std::string take;
  // The take's rate when the file's keys do not tell it (a take of one key
  // per node). The keys' own spacing is used otherwise.
  // [Units] frames per second. [Limit] (0, 10000].
  std::optional<double> fps_if_unknown;
  // Sample at this rate instead of the keys' own (--source-fps).
  std::optional<double> fps;
};

struct SceneMotion {
  Motion motion;               // file units (see metres_per_unit), Y up
  double metres_per_unit = 1;  // as the file states it
  std::string format;          // "fbx", "gltf" or "collada"
  std::string take;            // the take read
};

// The names of the takes in a scene file, in file order (an unnamed take is
// "take N", 1-based; a repeated name gets " (N)"). Errors: a file that is not
// a readable scene (with the parser's message), a scene without animation.
Result<std::vector<std::string>> list_scene_takes(const std::string& path);

// Reads one take of a scene file as a motion. Errors name the file (and the
// take and node where they are about one): not a readable scene, no
// animation ("a mesh or a rig alone"), an unknown take, a take that animates
// one node and no skeleton, non-uniform, negative or animated scale, keys
// that are not finite or go back in time, more joints or frames than the
// limits.
Result<SceneMotion> read_scene_motion(const std::string& path, const SceneReadOptions& options = {});

// The same for a file's bytes (the fuzzer's entry point): `name`'s
// extension picks the format and names the errors. A .gltf parsed this way
// finds no buffer files beside it; embedded (data URI) buffers work.
Result<SceneMotion> parse_scene_motion(std::string_view bytes, const std::string& name,
                                       const SceneReadOptions& options = {});

}  // namespace fg
