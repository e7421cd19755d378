#include "distance_reference.h"

#include <algorithm>
#include <cmath>

namespace fg {

namespace {

// The raw sums of the closed form for frames i and j, in double.
struct WindowSums {
  double wt = 0, x = 0, z = 0, x2 = 0, z2 = 0, a = 0, b = 0, xx = 0, xz = 0, y = 0;
  double c() const { return xx - (x * x2 + z * z2) / wt; }
  double s() const { return xz - (x * z2 - z * x2) / wt; }
  double min_sum() const {
    const double aa = a - (x * x + z * z) / wt, bb = b - (x2 * x2 + z2 * z2) / wt;
    return aa + bb - 2.0 * y - 2.0 * std::hypot(c(), s());
  }
};

WindowSums start_sums(const PoseFeatures& pf, int si, int sj) {
  WindowSums r;
  for (int k = 0; k < pf.window(); ++k) {
    for (int q = 0; q < pf.joint_count(); ++q) {
      const double w = pf.joint_weights()[static_cast<std::size_t>(q)];
      if (w == 0.0) continue;
      const Vec3 p = pf.position(si + k, q), p2 = pf.position(sj + k, q);
      const double x = p.x, y = p.y, z = p.z, x2 = p2.x, y2 = p2.y, z2 = p2.z;
      r.wt += w;
      r.x += w * x;
      r.z += w * z;
      r.x2 += w * x2;
      r.z2 += w * z2;
      r.a += w * (x * x + y * y + z * z);
      r.b += w * (x2 * x2 + y2 * y2 + z2 * z2);
      r.xx += w * (x * x2 + z * z2);
      r.xz += w * (x * z2 - z * x2);
      r.y += w * y * y2;
    }
  }
  return r;
}

WindowSums window_sums(const PoseFeatures& pf, int i, int j) {
  return start_sums(pf, pf.window_start(i), pf.window_start(j));
}

double exact_window_distance(const PoseFeatures& pf, int si, int sj) {
  const WindowSums r = start_sums(pf, si, sj);
  return std::sqrt(std::max(r.min_sum(), 0.0) / r.wt) / pf.height();
}

}  // namespace

double reference_distance(const PoseFeatures& pf, int i, int j) {
  return exact_window_distance(pf, pf.window_start(i), pf.window_start(j));
}

WindowAlignment reference_alignment(const PoseFeatures& pf, int i, int j) {
  const WindowSums r = window_sums(pf, i, j);
  WindowAlignment al;
  al.theta = std::atan2(r.s(), r.c());
  const double c = std::cos(al.theta), s = std::sin(al.theta);
  // T(p') = R_θ p' + (x0, 0, z0) with R_θ (x, z) = (x c + z s, −x s + z c).
  al.x0 = (r.x - (c * r.x2 + s * r.z2)) / r.wt;
  al.z0 = (r.z - (-s * r.x2 + c * r.z2)) / r.wt;
  al.min_sum = r.min_sum();
  return al;
}

}  // namespace fg
