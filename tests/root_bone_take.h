// A shared take moved onto a root bone, as game rigs carry root motion
// (iClone's RL_BoneRoot, Unreal's root): the bone holds the whole path
// (height too) and the heading, the hips below it only turn. For the tests
// of root-bone rigs (issue 19).
#pragma once

#include <cmath>
#include <vector>

#include "fatgraph/core/motion.h"
#include "fatgraph/core/quat.h"

namespace fg::test {

// The heading of the hips (their +Z on the floor), per frame.
inline std::vector<float> hips_headings(const Motion& m) {
  std::vector<float> h;
  for (int f = 0; f < m.frame_count; ++f) {
    const Vec3 z = rotate(m.frame_rotations(f)[0], Vec3{0.0f, 0.0f, 1.0f});
    h.push_back(std::atan2(z.x, z.z));
  }
  return h;
}

// `m` as a game rig has it: a root bone carrying the whole path (height
// too) and the heading, the hips below it turning only (no position
// channels), as iClone's RL_BoneRoot.
inline Motion on_a_root_bone(const Motion& m) {
  Motion out;
  const Skeleton& s = m.skeleton;
  out.skeleton.add_joint("RL_BoneRoot", -1, Vec3{}, RotationOrder::kZYX, true);
  for (int j = 0; j < s.joint_count(); ++j) {
    const auto u = static_cast<std::size_t>(j);
    out.skeleton.add_joint(s.names[u], s.parents[u] + 1, j == 0 ? Vec3{} : s.offsets[u],
                           s.rotation_orders[u], j == 0 ? false : bool(s.has_position_channels[u]));
  }
  for (const EndSite& e : s.end_sites) out.skeleton.end_sites.push_back({e.joint + 1, e.offset});
  out.frame_time = m.frame_time;
  out.resize(m.frame_count);
  const std::vector<float> heading = hips_headings(m);
  for (int f = 0; f < m.frame_count; ++f) {
    const Quat yaw = quat_from_axis_angle({0.0f, 1.0f, 0.0f}, heading[static_cast<std::size_t>(f)]);
    auto rot = out.frame_rotations(f);
    auto tr = out.frame_translations(f);
    rot[0] = yaw;
    tr[0] = m.frame_translations(f)[0];
    rot[1] = normalize(conjugate(yaw) * m.frame_rotations(f)[0]);
    tr[1] = Vec3{};
    for (int j = 1; j < m.joint_count(); ++j) {
      rot[static_cast<std::size_t>(j + 1)] = m.frame_rotations(f)[static_cast<std::size_t>(j)];
      tr[static_cast<std::size_t>(j + 1)] = m.frame_translations(f)[static_cast<std::size_t>(j)];
    }
  }
  return out;
}

}  // namespace fg::test
