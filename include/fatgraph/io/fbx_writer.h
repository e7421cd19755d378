// Writing motion as FBX, through Assimp's exporter (Debian libassimp-dev):
// what DCC tools and engines that do not take glTF import.
//
// What the file holds:
// - one node per joint, named as the joint, children as the skeleton's; its
//   rest transform is the joint's offset with no rotation, so that the rest
//   pose is the skeleton's zero-rotation pose (a rig with a rest pose of its
//   own, read from FBX or glTF, is first re-expressed by
//   with_rest_as_zero_pose(), as save_gltf() does);
// - one leaf node per end site, "<joint>_end" ("_2", "_3"... where taken),
//   so that importers draw the last bone of each chain to its tip;
// - one animation stack, named after the motion's source file stem ("take"
//   when it has none), with a rotation and a translation curve for every
//   joint (the translation is the offset where the joint has no position
//   channels) and key k at frame k.
// The file is FBX ASCII (version 7.5), which Assimp and the tools built on
// Autodesk's FBX SDK read, but Blender does not (it reads FBX binary only:
// give Blender glTF). Assimp 5.2's binary FBX writer is not used: it leaves
// out the null records that close nested lists, and neither Assimp nor
// Blender reads its files back.
// Lengths are written in centimetres, FBX's own unit (the global settings'
// UnitScaleFactor is 1: one unit is one centimetre), with +Y up, +Z front
// and +X right, which is what Assimp's exporter declares; fatgraph's reader
// reads it back in metres. Key times are seconds; Assimp declares 24 frames
// a second in the global settings whatever the keys, so readers should take
// the rate from the keys (fatgraph's does).
#pragma once

#include <string>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg {

// Whether this build writes FBX (Assimp was found when it was configured).
// Without it save_fbx() refuses every file, saying so.
bool fbx_writing_supported();

// Most frames times joints save_fbx() writes: each joint-frame takes about
// 163 bytes of FBX text, which Assimp holds in memory whole before it is
// written (31 joints at 120 fps: 53 minutes).
inline constexpr long long kMaxFbxJointFrames = 12'000'000;

// Writes `motion` (metres, Y up) to `path` (extension ".fbx", any letter
// case; anything else is kInvalidArgument). The file is written
// atomically (core/atomic_file.h): on any failure the target is left as it
// was and no partial file remains. Errors name `path`: an invalid motion
// (validate_motion()'s reason), a motion of no frames, more than
// kMaxFbxJointFrames (kUnsupported), a build without Assimp (kUnsupported),
// Assimp's own refusal, and the file system's (kIo).
Status save_fbx(const std::string& path, const Motion& motion);

}  // namespace fg
