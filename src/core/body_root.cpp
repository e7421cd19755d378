#include "fatgraph/core/body_root.h"

#include <cmath>

#include "fatgraph/core/forward_kinematics.h"

namespace fg {

namespace {

// Which joints keep their world position, and which their whole world
// transform, over the clip (one FK pass; both come from the same frames).
struct Constancy {
  std::vector<bool> position;
  std::vector<bool> transform;
};

Constancy measure_constancy(const Motion& m) {
  const auto n = static_cast<std::size_t>(m.joint_count());
  Constancy c{std::vector<bool>(n, true), std::vector<bool>(n, true)};
  if (m.frame_count < 2 || n == 0) return c;
  const double tol = kFixedJointTolerance * skeleton_size(m.skeleton);
  const double tol2 = tol * tol;
  // sin(angle / 2) of the turn from frame 0's rotation: the vector part of
  // q0⁻¹ q, exact near zero where an acos would round to nothing.
  const double half_angle = 0.5 * kFixedJointTolerance;
  std::vector<Transform> first(n), g(n);
  forward_kinematics(m, 0, first);
  for (int f = 1; f < m.frame_count; ++f) {
    forward_kinematics(m, f, g);
    for (std::size_t j = 0; j < n; ++j) {
      if (!c.position[j]) continue;  // moved: neither can be constant any more
      const Vec3 d = g[j].translation - first[j].translation;
      const double d2 = double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z;
      if (d2 > tol2) {
        c.position[j] = false;
        c.transform[j] = false;
        continue;
      }
      if (!c.transform[j]) continue;
      const Quat r = conjugate(first[j].rotation) * g[j].rotation;
      const double s = std::sqrt(double(r.x) * r.x + double(r.y) * r.y + double(r.z) * r.z);
      if (s > half_angle) c.transform[j] = false;
    }
  }
  return c;
}

}  // namespace

double skeleton_size(const Skeleton& s) {
  double size = 0.0;
  for (int j = 1; j < s.joint_count(); ++j) {
    const auto k = static_cast<std::size_t>(j);
    const bool animated = k < s.has_position_channels.size() && s.has_position_channels[k];
    if (!animated) size += length(s.offsets[k]);
  }
  for (const EndSite& e : s.end_sites) size += length(e.offset);
  return size;
}

int find_body_root(const Motion& m) {
  if (m.frame_count < 2 || m.joint_count() == 0) return 0;
  const Constancy c = measure_constancy(m);
  // A frozen clip has no moving body to find.
  bool any_moves = false;
  for (bool constant : c.transform) any_moves = any_moves || !constant;
  if (!any_moves) return 0;
  const Skeleton& s = m.skeleton;
  auto children_of = [&](int j, int& only_child) {
    int children = 0;
    for (int k = j + 1; k < s.joint_count(); ++k)
      if (s.parents[static_cast<std::size_t>(k)] == j) {
        ++children;
        only_child = k;
      }
    return children;
  };
  int j = 0;
  bool root_bone_seen = false;
  for (;;) {
    int only_child = -1;
    if (children_of(j, only_child) != 1) break;
    if (!c.transform[static_cast<std::size_t>(j)]) {
      // A moving joint whose one child branches (legs and spine) is a root
      // bone carrying the path and heading (see body_root.h); one at most.
      int grandchild = -1;
      if (root_bone_seen || children_of(only_child, grandchild) < 2) break;
      root_bone_seen = true;
    }
    j = only_child;
  }
  return j;
}

std::vector<bool> joints_fixed_in_world(const Motion& m) {
  std::vector<bool> fixed = measure_constancy(m).position;
  bool any_moves = false;
  for (bool f : fixed) any_moves = any_moves || !f;
  if (!any_moves) fixed.assign(fixed.size(), false);
  return fixed;
}

}  // namespace fg
