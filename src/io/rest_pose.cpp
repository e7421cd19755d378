#include "fatgraph/io/rest_pose.h"

#include <vector>

namespace fg {

Motion with_rest_as_zero_pose(const Motion& m) {
  if (m.skeleton.rest_rotations.empty()) return m;
  // With R the rest world rotations, a joint's world rotation W = W_p L
  // becomes W R^-1 on the new axes: L' = R_p L R^-1, and vectors in the
  // parent's axes turn by R_p.
  const std::vector<Quat> rest = rest_world_rotations(m.skeleton);
  Motion out = m;
  Skeleton& s = out.skeleton;
  s.rest_rotations.clear();
  const int n = s.joint_count();
  for (int j = 1; j < n; ++j) {
    const auto u = static_cast<std::size_t>(j);
    s.offsets[u] = rotate(rest[static_cast<std::size_t>(s.parents[u])], s.offsets[u]);
  }
  for (EndSite& e : s.end_sites) e.offset = rotate(rest[static_cast<std::size_t>(e.joint)], e.offset);
  for (int f = 0; f < m.frame_count; ++f) {
    const auto rot_in = m.frame_rotations(f);
    const auto tr_in = m.frame_translations(f);
    auto rot = out.frame_rotations(f);
    auto tr = out.frame_translations(f);
    for (int j = 0; j < n; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const int p = s.parents[u];
      const Quat turned = p < 0 ? rot_in[u] : rest[static_cast<std::size_t>(p)] * rot_in[u];
      rot[u] = normalize(turned * conjugate(rest[u]));
      if (p >= 0) tr[u] = rotate(rest[static_cast<std::size_t>(p)], tr_in[u]);
    }
  }
  return out;
}

}  // namespace fg
