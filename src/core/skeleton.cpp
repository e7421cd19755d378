#include "fatgraph/core/skeleton.h"

#include <cmath>
#include <unordered_set>

#include "fatgraph/core/assert.h"

namespace fg {

std::optional<int> Skeleton::find(std::string_view name) const {
  for (int j = 0; j < joint_count(); ++j)
    if (names[static_cast<std::size_t>(j)] == name) return j;
  return std::nullopt;
}

int Skeleton::add_joint(std::string name, int parent, Vec3 offset, RotationOrder order,
                        bool position_channels) {
  FG_ASSERT(parent < joint_count() && (parent >= 0 || names.empty()),
            "add_joint: the parent must be an earlier joint (only the first joint has none)");
  names.push_back(std::move(name));
  parents.push_back(parent);
  offsets.push_back(offset);
  rotation_orders.push_back(order);
  has_position_channels.push_back(position_channels);
  if (!rest_rotations.empty()) rest_rotations.push_back(quat_identity());
  return joint_count() - 1;
}

std::vector<Quat> rest_world_rotations(const Skeleton& s) {
  std::vector<Quat> world(static_cast<std::size_t>(s.joint_count()), quat_identity());
  if (s.rest_rotations.empty()) return world;
  for (int j = 0; j < s.joint_count(); ++j) {
    const int p = s.parents[static_cast<std::size_t>(j)];
    const Quat local = s.rest_rotations[static_cast<std::size_t>(j)];
    world[static_cast<std::size_t>(j)] =
        p < 0 ? local : normalize(world[static_cast<std::size_t>(p)] * local);
  }
  return world;
}

Status validate_skeleton(const Skeleton& s) {
  const auto bad = [](std::string message) { return Error{{}, 0, std::move(message)}; };
  const std::size_t n = s.names.size();
  if (n == 0) return bad("skeleton has no joints");
  if (s.parents.size() != n || s.offsets.size() != n || s.rotation_orders.size() != n ||
      s.has_position_channels.size() != n)
    return bad("skeleton arrays have different sizes");
  if (!s.rest_rotations.empty() && s.rest_rotations.size() != n)
    return bad("skeleton has rest rotations for some joints only");
  for (const Quat& q : s.rest_rotations) {
    const float norm = dot(q, q);
    if (!(std::isfinite(norm) && std::fabs(norm - 1.0f) < 1e-3f))
      return bad("skeleton has a rest rotation that is not a unit quaternion");
  }
  if (s.parents[0] != -1) return bad("joint 0 must be the root (parent -1)");
  std::unordered_set<std::string_view> seen;
  for (std::size_t j = 0; j < n; ++j) {
    if (j > 0 && (s.parents[j] < 0 || static_cast<std::size_t>(s.parents[j]) >= j))
      return bad("joint '" + s.names[j] + "' has a parent that does not precede it");
    if (!is_finite(s.offsets[j])) return bad("joint '" + s.names[j] + "' has a non-finite offset");
    if (s.names[j].empty()) return bad("joint " + std::to_string(j) + " has no name");
    if (!seen.insert(s.names[j]).second)
      return bad("joint name '" + s.names[j] + "' is used twice");
  }
  for (const EndSite& e : s.end_sites) {
    if (e.joint < 0 || static_cast<std::size_t>(e.joint) >= n)
      return bad("end site of an unknown joint");
    if (!is_finite(e.offset)) return bad("end site with a non-finite offset");
  }
  return Ok{};
}

}  // namespace fg
