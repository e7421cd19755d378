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

// World positions of `source`'s joints and end sites against the joints of
// the same name (an end site's is "<joint>_end") in `back`, every frame
// both have. Returns the largest distance in metres; a joint `back` lacks
// fails the current test.
double worst_position_error(const Motion& source, const Motion& back);

}  // namespace fg::test
