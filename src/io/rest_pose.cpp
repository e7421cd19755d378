#include "fatgraph/io/rest_pose.h"

#include <vector>

namespace fg {

bool same_rig(const Skeleton& a, const Skeleton& b) {
  if (a.joint_count() != b.joint_count()) return false;
  for (int j = 0; j < a.joint_count(); ++j) {
    const auto k = b.find(a.names[static_cast<std::size_t>(j)]);
    if (!k) return false;
    const int pa = a.parents[static_cast<std::size_t>(j)], pb = b.parents[static_cast<std::size_t>(*k)];
    if ((pa < 0) != (pb < 0)) return false;
    if (pa >= 0 && a.names[static_cast<std::size_t>(pa)] != b.names[static_cast<std::size_t>(pb)])
      return false;
    // The bones in the same local axes: a BVH and a glTF of one body share
    // names but not axes, and a rest pose belongs to one of them.
    const Vec3 oa = a.offsets[static_cast<std::size_t>(j)], ob = b.offsets[static_cast<std::size_t>(*k)];
    if (pa >= 0 && length(oa - ob) > 1e-3f * length(oa) + 1e-5f) return false;
  }
  return true;
}

Status set_rest_pose(Skeleton& skeleton, const Motion& pose, int frame) {
  if (!same_rig(skeleton, pose.skeleton))
    return Error{pose.source, 0,
                 "a rest pose must be of the same rig (the same joints, each below the same "
                 "parent) as the skeleton it is for"};
  if (frame < 0 || frame >= pose.frame_count)
    return Error{pose.source, 0,
                 "rest pose frame " + std::to_string(frame) + " is out of range (the file has " +
                     std::to_string(pose.frame_count) + " frames)",
                 ErrorCode::kInvalidArgument, "rest_pose"};
  std::vector<Quat> rest(static_cast<std::size_t>(skeleton.joint_count()));
  for (int j = 0; j < skeleton.joint_count(); ++j)
    rest[static_cast<std::size_t>(j)] = normalize(
        pose.frame_rotations(frame)[static_cast<std::size_t>(*pose.skeleton.find(skeleton.names[static_cast<std::size_t>(j)]))]);
  skeleton.rest_rotations = std::move(rest);
  return Ok{};
}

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
