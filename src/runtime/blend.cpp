#include "fatgraph/runtime/blend.h"

#include <cmath>

namespace fg::rt {

Quat blend_rotations_power(std::span<const Quat> samples, std::span<const float> weights,
                           Quat start, int iterations) {
  Quat v = start;
  for (int it = 0; it < iterations; ++it) {
    Quat acc{0.0f, 0.0f, 0.0f, 0.0f};
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const Quat q = samples[i];
      const float d = weights[i] * dot(q, v);
      acc.w += d * q.w;
      acc.x += d * q.x;
      acc.y += d * q.y;
      acc.z += d * q.z;
    }
    v = normalize(acc);
  }
  return v;
}

Quat blend_rotations_nlerp(std::span<const Quat> samples, std::span<const float> weights) {
  Quat acc{0.0f, 0.0f, 0.0f, 0.0f};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Quat q = samples[i];
    const float w = dot(q, samples[0]) < 0.0f ? -weights[i] : weights[i];
    acc.w += w * q.w;
    acc.x += w * q.x;
    acc.y += w * q.y;
    acc.z += w * q.z;
  }
  return normalize(acc);
}

Quat quat_exp_fast(Vec3 v) {
  const float t2 = dot(v, v);  // angle squared
  if (t2 < 1.0f) {
    // h = angle / 2; cos h and sin(h) / angle by their Taylor series to h^6.
    const float h2 = 0.25f * t2;
    const float c = 1.0f - h2 * (0.5f - h2 * (1.0f / 24.0f - h2 * (1.0f / 720.0f)));
    const float s =
        0.5f * (1.0f - h2 * (1.0f / 6.0f - h2 * (1.0f / 120.0f - h2 * (1.0f / 5040.0f))));
    return {c, v.x * s, v.y * s, v.z * s};
  }
  const float angle = std::sqrt(t2);
  const float s = std::sin(0.5f * angle) / angle;
  return {std::cos(0.5f * angle), v.x * s, v.y * s, v.z * s};
}

}  // namespace fg::rt
