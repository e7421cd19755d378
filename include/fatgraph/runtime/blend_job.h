// The blend of a fat edge's members at one reference time, as a job over
// caller-owned buffers (the ozz-animation shape: fill in the fields, then
// validate() once and run() every frame). It is what Character computes
// each frame before its root motion, inertialization and foot locking, for
// an engine that brings its own state machine, IK or job system.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fatgraph/core/error.h"
#include "fatgraph/core/quat.h"
#include "fatgraph/runtime/asset.h"
#include "fatgraph/runtime/blend.h"

namespace fg::rt {

struct BlendJob {
  // The asset (validated: load_asset / deserialize_asset / the compiler
  // give one) and the fat edge whose members are blended.
  const Asset* asset = nullptr;
  int fat_edge = -1;
  // Members as indices among the edge's own (0 .. member_count - 1), and
  // their weights (same count, finite, >= -1, with a positive sum; the job
  // normalises them to sum 1). Zero weights cost nothing.
  std::span<const std::int32_t> members{};
  std::span<const float> weights{};
  // On the edge's reference: [0, reference frame count - 1]. Each member is
  // sampled through its time map at this time (Shin & Oh section 5.1).
  float reference_frame = 0.0f;
  // Power-iteration steps ([Limit] 1..kMaxBlendIterations), started from `seed` (joint_count
  // rotations, in the layout of `rotations`: last frame's output is ideal,
  // one step then suffices) or, when `seed` is empty, from the heaviest
  // member's own pose at that time (then take 4, more where the members
  // differ widely; the character starts an edge at the exact average).
  int iterations = 4;
  std::span<const Quat> seed{};
  // Working memory, not kept between runs: at least
  // scratch_floats(*asset, members.size()) floats and
  // scratch_indices(members.size()) indices.
  std::span<float> scratch{};
  std::span<std::int32_t> index_scratch{};

  // Output: joint_count local rotations; element 0 is the root's rotation
  // in the character's heading frame (turn it by the heading for the world).
  std::span<Quat> rotations{};
  // Output, optional: the blended root height above the floor (metres).
  float* root_height = nullptr;

  // Scratch a job over `member_count` members needs.
  static std::size_t scratch_floats(const Asset& asset, std::size_t member_count);
  static std::size_t scratch_indices(std::size_t member_count) { return 2 * member_count; }

  // Every field checked against the contract above. O(members).
  [[nodiscard]] Status validate() const;
  // validate(), then the blend. Allocates nothing. Safe to run on any
  // thread with its own buffers (the asset is only read).
  [[nodiscard]] Status run() const;
};

}  // namespace fg::rt
