// The pose kernels the character and the jobs share (internal to the run
// time): locating a member at a reference time, and the power-iteration
// blend over structure-of-arrays poses (Asset::rotations' layout).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "fatgraph/runtime/asset.h"

namespace fg::rt::detail {

// Member `m` at reference frame t: its fractional frame, as an asset-wide
// frame index and a fraction towards the next frame.
inline void locate(const Asset& a, int m, float t, int ref_last, std::int32_t& frame,
                   float& fraction) {
  const Member& mem = a.members()[static_cast<std::size_t>(m)];
  const Segment& seg = a.segments()[static_cast<std::size_t>(mem.segment)];
  const float* map = a.time_maps().data() + mem.time_map_first;
  const int r = std::min(static_cast<int>(t), ref_last - 1);
  const float f = map[r] + (t - static_cast<float>(r)) * (map[r + 1] - map[r]);
  const int k = std::clamp(static_cast<int>(f), 0, seg.frame_count - 2);
  frame = seg.first_frame + k;
  fraction = std::clamp(f - static_cast<float>(k), 0.0f, 1.0f);
}

// acc += w (q·v) q for every joint, q the member's rotation between frames
// a and b at fraction u: one power-iteration term (blend.h), all joints at once.
void accumulate_member(const float* __restrict a, const float* __restrict b, float u, float w,
                       const float* __restrict v, float* __restrict acc, std::size_t stride);

// out = acc / |acc| per joint (identity for a zero sum).
void normalize_all(const float* __restrict acc, float* __restrict out, std::size_t stride);

// `iterations` power steps of the blend of `count` members (asset-wide
// indices `members`, weights `weights` summing to 1) of an edge whose
// reference has ref_last + 1 frames, at reference frame t, from `start`
// (may alias `out`). `accumulator`: 4 * stride floats. `frames` and
// `fractions` (count each) receive where each member was sampled. Returns
// the blended root height.
float blend_members(const Asset& asset, const std::int32_t* members, const float* weights,
                    std::size_t count, float t, int ref_last, const float* start, float* out,
                    float* accumulator, std::int32_t* frames, float* fractions, int iterations);

// What blend_members' power steps converge to, exactly: per joint the
// dominant eigenvector of M = Σ wᵢ qᵢ qᵢᵀ (qᵢ the lerp between a member's
// frames, as the power step takes it), by squaring M five times (M^32), in
// the hemisphere of `seed` (may alias `out`), whose share of a tied
// eigenvalue's space it keeps. `moments`: 10 * stride floats. For an edge's
// start, not per frame. Returns the blended root height.
float average_members(const Asset& asset, const std::int32_t* members, const float* weights,
                      std::size_t count, float t, int ref_last, const float* seed, float* out,
                      float* moments, std::int32_t* frames, float* fractions);

// The heaviest of `count` members' own pose at reference frame t (between
// its two frames), into `out`: the seed from which a new blend converges
// fastest. `accumulator`, `frames`, `fractions` as blend_members'.
void heaviest_member_pose(const Asset& asset, const std::int32_t* members, const float* weights,
                          std::size_t count, float t, int ref_last, float* out, float* accumulator,
                          std::int32_t* frames, float* fractions);

}  // namespace fg::rt::detail
