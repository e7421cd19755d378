#include "fatgraph/io/up_axis.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "fatgraph/core/body_root.h"
#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/forward_kinematics.h"

namespace fg {

const char* to_string(UpAxis axis) { return axis == UpAxis::kZ ? "z" : "y"; }

void convert_z_up_to_y_up(Motion& m) {
  if (m.joint_count() == 0) return;
  const float half = std::sqrt(0.5f);
  const Quat turn{half, -half, 0.0f, 0.0f};  // -90° about +X
  for (int f = 0; f < m.frame_count; ++f) {
    Quat& q = m.frame_rotations(f)[0];
    q = normalize(turn * q);
    Vec3& t = m.frame_translations(f)[0];
    t = {t.x, t.z, -t.y};
  }
}

std::optional<UpAxis> detect_up_axis(const Motion& m) {
  const int head = find_head_joint(m.skeleton);
  if (head < 0 || m.frame_count == 0) return std::nullopt;
  const auto body = static_cast<std::size_t>(find_body_root(m));
  if (body == static_cast<std::size_t>(head)) return std::nullopt;
  std::vector<Transform> g(static_cast<std::size_t>(m.joint_count()));
  // Unit directions, so that a few frames far from the body (a jump, a
  // fall) weigh no more than any other.
  double x = 0.0, y = 0.0, z = 0.0;
  const int step = std::max(1, m.frame_count / 400);
  for (int f = 0; f < m.frame_count; f += step) {
    forward_kinematics(m, f, g);
    const Vec3 d = g[static_cast<std::size_t>(head)].translation - g[body].translation;
    const double n = length(d);
    if (!(n > 0.0)) continue;
    x += d.x / n;
    y += d.y / n;
    z += d.z / n;
  }
  const double n = std::sqrt(x * x + y * y + z * z);
  if (!(n > 0.0)) return std::nullopt;
  // Within 45° of the axis: nearer to it than to any other.
  const double cos_limit = std::cos(45.0 * 3.14159265358979323846 / 180.0);
  if (y / n >= cos_limit) return UpAxis::kY;
  if (z / n >= cos_limit) return UpAxis::kZ;
  return std::nullopt;
}

}  // namespace fg
