// Joint hierarchy of a character, independent of the file it came from.
//
// Joints are stored in depth-first order, so parents[j] < j for every joint
// but the root (index 0, parent -1). Offsets are in the parent's frame, in
// the file's units as read and in metres after import_motion(). The zero-rotation pose is whatever
// the source file says it is: it is not assumed to be a T-pose, or even upright.
//
// The rest pose is the pose in which two skeletons of one body are the same
// pose (the T-pose a rig is bound in, a BVH's zero pose), whatever each
// bone's local axes: retargeting (character_mapping.h) transfers rotations
// relative to it. For BVH and ASF it is the zero-rotation pose; a scene
// file's rig (FBX, glTF) states its own, which rest_rotations holds.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/euler.h"
#include "fatgraph/core/quat.h"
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
  // Each joint's local rotation in the rest pose; empty when the rest pose
  // is the zero-rotation pose (every joint's identity), else one per joint.
  std::vector<Quat> rest_rotations;

  int joint_count() const { return static_cast<int>(names.size()); }
  // Index of the joint named `name` (exact match), or nullopt.
  std::optional<int> find(std::string_view name) const;
  // The joint's rest rotation (identity when rest_rotations is empty).
  Quat rest_rotation(int joint) const {
    return rest_rotations.empty() ? quat_identity()
                                  : rest_rotations[static_cast<std::size_t>(joint)];
  }
  // Appends a joint and returns its index (at rest with the identity when
  // rest_rotations is in use). Precondition: parent < joint_count().
  int add_joint(std::string name, int parent, Vec3 offset,
                RotationOrder order = RotationOrder::kZYX, bool position_channels = false);
};

// Each joint's world rotation in the rest pose (rest_rotations composed from
// the root down), one per joint.
std::vector<Quat> rest_world_rotations(const Skeleton& skeleton);

// Checks the invariants above (sizes agree, depth-first parents, finite
// offsets, unique non-empty names, unit rest rotations). The error names no file; the caller
// knows which it read.
Status validate_skeleton(const Skeleton& skeleton);

}  // namespace fg
