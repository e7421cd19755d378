#include "fatgraph/runtime/two_bone_ik.h"

#include <algorithm>
#include <cmath>

#include "quat_ops.h"

namespace fg::rt {

namespace {

// sin of the knee angle above which the leg's own plane says how it bends.
constexpr float kClearlyBent = 0.1f;

Quat about(Vec3 unit_axis, float angle) {
  const float s = std::sin(0.5f * angle);
  return {std::cos(0.5f * angle), unit_axis.x * s, unit_axis.y * s, unit_axis.z * s};
}

// The smallest rotation taking direction a onto direction b (unit vectors);
// identity when they are (anti)parallel within float precision.
Quat between(Vec3 a, Vec3 b) {
  const Vec3 axis = cross(a, b);
  const float s = length(axis);
  const float c = std::clamp(dot(a, b), -1.0f, 1.0f);
  if (s < 1e-7f) return quat_identity();
  return about(axis / s, std::atan2(s, c));
}

}  // namespace

TwoBoneSolution solve_two_bone_ik(const TwoBoneChain& chain, Vec3 target, Vec3 hinge_axis,
                                  KneeRange knee) {
  TwoBoneSolution out;
  out.ankle = chain.ankle;
  const Vec3 thigh = chain.knee - chain.hip, shin = chain.ankle - chain.knee;
  const float l1 = length(thigh), l2 = length(shin);
  const Vec3 to_target = target - chain.hip;
  const float d = length(to_target);
  if (!(l1 > 1e-6f && l2 > 1e-6f) || !(d > 1e-6f) || !std::isfinite(d)) {
    out.reach = length(chain.ankle - chain.hip);
    if (l1 > 1e-6f && l2 > 1e-6f)
      out.knee_angle = std::acos(std::clamp(dot(thigh, shin) / (l1 * l2), -1.0f, 1.0f));
    out.knee_angle = 3.14159265f - out.knee_angle;
    return out;
  }
  // The reach: softened near the full length, at least the folded length.
  // The softening starts no earlier than the chain's own extension: a
  // target the leg as given already reaches (a walking leg in mid-stance
  // is within 3% of straight) is met exactly, else a held foot would sink
  // short of it and slide as the hip passes over it.
  const float full = l1 + l2;
  const float own = length(chain.ankle - chain.hip);
  const float start = std::clamp(own, (1.0f - kSoftReach) * full, (1.0f - kLeastSoftReach) * full);
  const float soft = full - start;
  float reach = d;
  if (d > start) reach = start + soft * (1.0f - std::exp(-(d - start) / soft));
  reach = std::max(reach, std::fabs(l1 - l2) + 1e-4f * full);
  out.reach = reach;

  // Knee: the angle between the bones at the knee that gives that reach,
  // turned about the leg's own plane's normal while the knee is clearly
  // bent the way the hinge bends; about the hinge otherwise (a leg at or
  // past straight, whose plane normal is noise or points backwards:
  // following it would fold the knee the wrong way).
  const Vec3 up_bone = chain.hip - chain.knee;  // knee to hip
  float want =
      std::acos(std::clamp((l1 * l1 + l2 * l2 - reach * reach) / (2.0f * l1 * l2), -1.0f, 1.0f));
  if (knee.least <= knee.most && (want < knee.least || want > knee.most)) {
    want = std::clamp(want, knee.least, knee.most);
    out.reach = std::sqrt(std::max(0.0f, l1 * l1 + l2 * l2 - 2.0f * l1 * l2 * std::cos(want)));
  }
  out.knee_angle = want;
  const Vec3 normal = cross(up_bone, shin);
  const float normal_length = length(normal);
  const Vec3 hinge = normalize(hinge_axis);
  Vec3 axis;
  float now;  // the shin's angle from the thigh about `axis`, in [0, 2 pi)
  if (normal_length > kClearlyBent * l1 * l2 && dot(normal, hinge) > 0.0f) {
    axis = normal / normal_length;
    now = std::atan2(normal_length, dot(up_bone, shin));
  } else {
    axis = hinge - up_bone * (dot(hinge, up_bone) / (l1 * l1));
    const float axis_length = length(axis);
    axis = axis_length > 1e-6f ? axis / axis_length : hinge;
    now = std::atan2(dot(normal, axis), dot(up_bone, shin));
    if (now < 0.0f) now += 2.0f * 3.14159265f;
  }
  float turn = want - now;
  if (turn < -3.14159265f) turn += 2.0f * 3.14159265f;
  out.knee = about(axis, turn);
  const Vec3 ankle = chain.knee + detail::rotated(out.knee, shin);

  // Hip: swing the hip-to-ankle line onto the target's direction.
  const Vec3 reach_now = ankle - chain.hip;
  const float reach_now_length = length(reach_now);
  if (reach_now_length > 1e-6f) out.hip = between(reach_now / reach_now_length, to_target / d);
  out.ankle = chain.hip + detail::rotated(out.hip, reach_now);
  return out;
}

}  // namespace fg::rt
