// Joint hierarchy of a character, independent of the file it came from.
//
// Joints are stored in depth-first order, so parents[j] < j for every joint
// but the root (index 0, parent -1). Offsets are in the parent's frame, in
// the file's units as read and in metres after import_motion(). The zero-rotation pose is whatever
// the source file says it is: it is not assumed to be a T-pose, or even upright.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/euler.h"
#include "fatgraph/core/vec3.h"

namespace fg {

// A fixed point at the tip of a leaf bone (BVH "End Site", the end of a
// childless ASF bone). It does not rotate by itself.
struct EndSite {
  int joint = 0;  // joint it hangs from
  Vec3 offset{};  // metres, in that joint's frame
};

struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> offsets;
  std::vector<EndSite> end_sites;
  // How the source file stored each joint, kept so that writing a BVH gives
  // back the same channel layout. Defaults for generated skeletons: ZYX and
  // position channels on the root only.
  std::vector<RotationOrder> rotation_orders;
  std::vector<bool> has_position_channels;

  int joint_count() const { return static_cast<int>(names.size()); }
  // Index of the joint named `name` (exact match), or nullopt.
  std::optional<int> find(std::string_view name) const;
  // Appends a joint and returns its index. Precondition: parent < joint_count().
  int add_joint(std::string name, int parent, Vec3 offset,
                RotationOrder order = RotationOrder::kZYX, bool position_channels = false);
};

// Checks the invariants above (sizes agree, depth-first parents, finite
// offsets, unique non-empty names). The error names no file; the caller
// knows which it read.
Status validate_skeleton(const Skeleton& skeleton);

}  // namespace fg
