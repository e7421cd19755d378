// What the writer tests (glTF, FBX) write and how they compare what they
// read back: a made motion that exercises every channel, and joint
// positions matched by name.
#pragma once

#include "fatgraph/core/motion.h"

namespace fg::test {

// Four joints, two end sites, a moving root and a second joint with
// position channels; rotations about every axis that cross the quaternion
// hemisphere between frames. 30 fps, source "/somewhere/made_take.bvh".
Motion made_motion(int frames = 40);

// World positions of `source`'s joints and end sites against `back`'s: a
// joint against the joint of the same name, an end site against the end
// site of the same-named joint (the k-th against the k-th), every frame
// both have. Returns the largest distance in metres; a skeleton read back
// with other joints or end sites fails the current test.
double worst_position_error(const Motion& source, const Motion& back);

}  // namespace fg::test
