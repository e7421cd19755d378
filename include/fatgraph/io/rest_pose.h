// Moving a rig's rest pose into its zero-rotation pose, for files that have
// no rest pose of their own (BVH): the same bones and motion, each joint's
// local axes turned to the world's at rest.
#pragma once

#include <string>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg {

// Whether `skeleton` is the rig `pose` was recorded on: the same joint
// names, each below a joint of the same name (or both roots), with the same
// offsets (within a thousandth of the bone and 10 µm: the same bones in the
// same local axes, in the same unit).
bool same_rig(const Skeleton& skeleton, const Skeleton& pose);

// Makes frame `frame` of `pose` the skeleton's rest pose: a file whose own
// rest is wrong or missing (an FBX without a skinned mesh holds the pose of
// the frame it was exported at) takes the T-pose or A-pose of a frame where
// the performer holds it. Errors (naming `pose`'s file): not the same rig,
// a frame out of range.
Status set_rest_pose(Skeleton& skeleton, const Motion& pose, int frame);

// `motion` on local axes that are the world's in its rest pose
// (Skeleton::rest_rotations): every offset and animated translation is
// turned into the new parent axes and every rotation compensated, so that
// each joint lands where it did (within float rounding) and the zero-rotation
// pose is the rest pose. The result has no rest_rotations; a motion without
// them is returned as it is.
Motion with_rest_as_zero_pose(const Motion& motion);

}  // namespace fg
