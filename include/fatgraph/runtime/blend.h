// Weighted averages of joint rotations (Shin & Oh section 5.1, after Park,
// Shin & Shin 2002): the unit quaternion q that maximises Σ wᵢ (q·qᵢ)², the
// dominant eigenvector of M = Σ wᵢ qᵢ qᵢᵀ. It does not care whether a
// sample is given as qᵢ or −qᵢ, so no hemisphere bookkeeping is needed.
//
// The run time computes it by power iteration, v ← M v / |M v|, started from
// the previous frame's answer: M v = Σ wᵢ (qᵢ·v) qᵢ is one pass over the
// samples, as cheap as a normalised lerp, and because the samples of one
// joint are close together the second eigenvalue of M is tiny next to the
// first, so one step from a nearby start is already exact to float
// precision (docs/runtime.md has the measurements). A new edge has no
// nearby start: the character takes the exact eigenvector there (M squared
// five times), from the heaviest member's hemisphere.
#pragma once

#include <span>

#include "fatgraph/core/quat.h"

namespace fg::rt {

// Most power-iteration steps a blend may take per joint and frame
// (CharacterOptions::blend_iterations, BlendJob::iterations).
inline constexpr int kMaxBlendIterations = 8;

// `iterations` power steps from `start` (which must not be orthogonal to
// every sample). Weights >= 0, not all 0; sizes equal. Returns a unit
// quaternion in the hemisphere of `start`.
Quat blend_rotations_power(std::span<const Quat> samples, std::span<const float> weights,
                           Quat start, int iterations);

// Normalised weighted sum after flipping each sample into the hemisphere of
// the first: the cheap approximation, for comparison.
Quat blend_rotations_nlerp(std::span<const Quat> samples, std::span<const float> weights);

// exp of a rotation vector (axis times angle) as a unit quaternion, with a
// polynomial for angles below 1 rad (error < 1e-7) and the library's sin/cos
// above: the inertialization offsets are applied to every joint every frame.
Quat quat_exp_fast(Vec3 rotation_vector);

}  // namespace fg::rt
