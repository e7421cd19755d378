// Writing BVH files that Blender and other tools import.
//
// Each joint keeps the rotation order and position channels recorded in its
// Skeleton (joints without a record get ZYX and, for the root, positions).
// End Sites are written where the skeleton has them. A rig with a rest pose
// of its own (Skeleton::rest_rotations) is written with that rest as the
// zero pose (with_rest_as_zero_pose(), rest_pose.h): BVH has no other. Values are written in
// the motion's units (metres after import) times `unit_scale`, with enough
// digits that reading the file back gives the same joint positions to well
// under a micrometre.
#pragma once

#include <ostream>
#include <string>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg {

struct BvhWriteOptions {
  // Written length = stored length * unit_scale (e.g. 100 for centimetres).
  double unit_scale = 1.0;
};

// Writes the motion as BVH text. Precondition: validate_motion() is empty.
void write_bvh(std::ostream& out, const Motion& motion, const BvhWriteOptions& options = {});

// Writes to `path` atomically: a temporary file beside it, renamed over the
// target only when complete, so a failure never leaves a partial file.
Status save_bvh(const std::string& path, const Motion& motion, const BvhWriteOptions& options = {});

}  // namespace fg
