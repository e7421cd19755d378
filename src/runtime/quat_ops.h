// Inline quaternion operations for the per-frame loops: core's versions are
// out of line and divide; these multiply by one reciprocal root. Same
// conventions as core/quat.h.
#pragma once

#include <cmath>

#include "fatgraph/core/quat.h"
#include "fatgraph/core/transform.h"

namespace fg::rt::detail {

inline Quat normalized(Quat q) {
  const float n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
  if (!(n2 > 0.0f)) return quat_identity();
  const float s = 1.0f / std::sqrt(n2);
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}

inline Vec3 rotated(Quat q, Vec3 v) {
  // v' = v + 2w(u x v) + 2u x (u x v), u the vector part.
  const float tx = 2.0f * (q.y * v.z - q.z * v.y);
  const float ty = 2.0f * (q.z * v.x - q.x * v.z);
  const float tz = 2.0f * (q.x * v.y - q.y * v.x);
  return {v.x + q.w * tx + (q.y * tz - q.z * ty), v.y + q.w * ty + (q.z * tx - q.x * tz),
          v.z + q.w * tz + (q.x * ty - q.y * tx)};
}

inline Transform compose(const Transform& parent, Quat local_rotation, Vec3 local_offset) {
  const Vec3 p = rotated(parent.rotation, local_offset);
  return {parent.rotation * local_rotation,
          {p.x + parent.translation.x, p.y + parent.translation.y, p.z + parent.translation.z}};
}

}  // namespace fg::rt::detail
