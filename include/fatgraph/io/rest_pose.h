// Moving a rig's rest pose into its zero-rotation pose, for files that have
// no rest pose of their own (BVH): the same bones and motion, each joint's
// local axes turned to the world's at rest.
#pragma once

#include "fatgraph/core/motion.h"

namespace fg {

// `motion` on local axes that are the world's in its rest pose
// (Skeleton::rest_rotations): every offset and animated translation is
// turned into the new parent axes and every rotation compensated, so that
// each joint lands where it did (within float rounding) and the zero-rotation
// pose is the rest pose. The result has no rest_rotations; a motion without
// them is returned as it is.
Motion with_rest_as_zero_pose(const Motion& motion);

}  // namespace fg
