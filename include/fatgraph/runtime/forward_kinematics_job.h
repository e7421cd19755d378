// World transforms of a character pose, as a job over caller-owned buffers
// (as BlendJob): local rotations (the root's in the world) and the root's
// world position in, one world transform per joint out. Every joint below
// the root sits at its rest offset, as the asset stores rotations only.
#pragma once

#include <span>

#include "fatgraph/core/error.h"
#include "fatgraph/core/transform.h"
#include "fatgraph/runtime/asset.h"

namespace fg::rt {

struct ForwardKinematicsJob {
  const Asset* asset = nullptr;
  // joint_count rotations: element 0 the root's world rotation, the others
  // local (Character::local_rotations() or a BlendJob's output turned by the
  // heading).
  std::span<const Quat> rotations{};
  Vec3 root_position{};      // world, metres
  std::span<Transform> out{};  // joint_count world transforms

  // Sizes, and a finite root position. O(1).
  [[nodiscard]] Status validate() const;
  // validate(), then parents before children. Allocates nothing.
  [[nodiscard]] Status run() const;
};

}  // namespace fg::rt
