// Which world axis is up in a file, and turning a Z-up clip into fatgraph's
// Y-up convention.
//
// BVH and ASF do not say which way is up. Most files are Y-up, but tools
// from the CAD/3ds Max side write Z-up: read as Y-up, such a character lies
// on its back and every height and floor-plane alignment is wrong.
#pragma once

#include <optional>

#include "fatgraph/core/motion.h"

namespace fg {

enum class UpAxis { kY, kZ };

// "y" or "z".
const char* to_string(UpAxis axis);

// Turns a Z-up clip into Y-up: every frame's root (joint 0) rotation and
// translation are rotated about +X by -90°, which takes +Z to +Y and +Y to
// -Z, so every world transform turns with it and the skeleton, its offsets
// and its rest pose are unchanged. Translations are mapped exactly
// ((x, y, z) -> (x, z, -y)); rotations by one float quaternion product.
void convert_z_up_to_y_up(Motion& motion);

// Which axis points up, told from the motion: the direction from the body
// root (body_root.h) to the head joint (find_head_joint(), body_scale.h),
// averaged over up to a few hundred frames, when it lies within 45° of +Y or
// of +Z (a 30° limit missed two of HDM05's crouched sneaking clips). nullopt
// when the skeleton has no head joint, the clip no frames, or the body is not
// upright along either axis (a crawl, a lying pose, a file up along X).
std::optional<UpAxis> detect_up_axis(const Motion& motion);

}  // namespace fg
