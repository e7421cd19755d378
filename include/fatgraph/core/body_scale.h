// Finding the unit of a file and the height of the character in it.
//
// Files rarely say their unit (BVH never does), and the zero-rotation pose is
// not always upright, so the height is measured on the motion itself: for
// each frame, the top of the head (the head joint, or the highest point of a
// head end site) above the lowest point of the body; the median over frames
// ignores kicks, jumps and crouches. Joints fixed in the world (a static root
// above the hips, see body_root.h) are left out: they are not the body.
#pragma once

#include <span>

#include "fatgraph/core/motion.h"

namespace fg {

// The first joint whose name contains "head" in any case ("forehead"
// excepted), or -1.
int find_head_joint(const Skeleton& skeleton);

// Median standing height of the character in the motion's own units.
// Returns 0 for a motion without frames.
double measure_height(const Motion& motion);

// Units the detector considers, as metres per file unit: metres,
// centimetres, millimetres, inches, and the CMU/Acclaim unit (1/0.45 inch).
std::span<const double> candidate_units();

// The candidate unit that makes `height_in_file_units` closest (on a log
// scale) to an adult's 1.7 m. Returns 1 for a non-positive height.
double detect_unit(double height_in_file_units);

}  // namespace fg
