// Changing a clip's frame rate: slerp for rotations, lerp for translations.
#pragma once

#include "fatgraph/core/motion.h"

namespace fg {

// The clip sampled at `fps` frames per second over the same duration: the
// first frame is kept, frame k of the result is the source at time k / fps,
// and the last result frame is the last one at or before the source's end.
// Precondition: fps > 0 and finite.
Motion resample(const Motion& motion, double fps);

// Pose of `motion` at time t seconds (clamped to the clip), into caller-owned
// buffers of joint_count elements.
void sample_pose(const Motion& motion, double t, std::span<Quat> rotations,
                 std::span<Vec3> translations);

}  // namespace fg
