// Writing motion as glTF 2.0 (https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html),
// the format engines, viewers and Blender import.
//
// What the file holds:
// - one node per joint, named as the joint, its translation the skeleton's
//   offset (metres) and its rotation identity, so that the nodes' rest pose
//   is the skeleton's zero-rotation pose; children as the skeleton's;
// - one leaf node per end site, a child of its joint named "<joint>_end"
//   (with "_2", "_3"... where that name is taken), so viewers draw the last
//   bone of each chain to its tip;
// - one scene whose roots are joint 0 (and, with a skin, the figure's node);
// - one animation, named after the motion's source file stem ("take" when
//   it has none), with a LINEAR rotation channel for every joint and a
//   LINEAR translation channel for the root, for every joint with position
//   channels and for any other joint whose translation leaves its offset.
//   Key k is frame k at time k * frame_time seconds. Rotations are the
//   motion's local ones, normalized, in glTF's (x, y, z, w) order, each key
//   in the hemisphere of the one before so that interpolation takes the
//   short way.
// - with GltfWriteOptions::skin, a figure that any viewer shows: a
//   hexagonal prism around every bone (a joint to each child joint and end
//   site, in the zero-rotation pose) rigidly skinned to the bone's parent
//   joint, one material, and a skin over the joint and end-site nodes whose
//   inverse bind matrices are those of the zero-rotation pose.
//
// Units and axes are glTF's: metres, +Y up, which is fatgraph's convention
// after import_motion() (core/motion.h); the writer converts nothing.
// Lengths and times are written as 32-bit floats, as glTF stores them.
#pragma once

#include <string>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg {

// Whether this build writes glTF (tinygltf was found when it was
// configured). Without it save_gltf() refuses every file, saying so.
bool gltf_writing_supported();

struct GltfWriteOptions {
  // Add the generated skinned figure (a mesh, a material and a skin) to the
  // skeleton and its animation. Needs at least one bone longer than
  // kGltfMinBoneLength.
  bool skin = false;
};

// Bones shorter than this (metres) get no prism in the skinned figure.
inline constexpr double kGltfMinBoneLength = 1e-6;

// Writes `motion` (metres, Y up) to `path`: a ".glb" path (any letter case)
// gets binary glTF, a ".gltf" path JSON glTF with its one buffer embedded as
// a base64 data URI; any other extension is refused (kInvalidArgument). The
// file is written atomically (core/atomic_file.h): on any failure the
// target is left as it was and no partial file remains. Errors name `path`:
// an invalid motion (validate_motion()'s reason), a motion of no frames,
// frame times that 32-bit floats cannot keep increasing (a clip too long
// for its rate), a motion too large for one glTF buffer (4 GiB), a skin
// asked of a skeleton without a bone to draw or of more than 65535 joints
// and end sites (field "skin"), a build without tinygltf (kUnsupported),
// and the file system's refusals (kIo).
Status save_gltf(const std::string& path, const Motion& motion,
                 const GltfWriteOptions& options = {});

}  // namespace fg
