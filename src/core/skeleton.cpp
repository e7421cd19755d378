#include "fatgraph/core/skeleton.h"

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
  return joint_count() - 1;
}

Status validate_skeleton(const Skeleton& s) {
  const auto bad = [](std::string message) { return Error{{}, 0, std::move(message)}; };
  const std::size_t n = s.names.size();
  if (n == 0) return bad("skeleton has no joints");
  if (s.parents.size() != n || s.offsets.size() != n || s.rotation_orders.size() != n ||
      s.has_position_channels.size() != n)
    return bad("skeleton arrays have different sizes");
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
