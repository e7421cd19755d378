#include "fatgraph/io/root_bone.h"

#include <cmath>

#include "fatgraph/core/quat.h"

namespace fg {

Result<Motion> with_root_bone(const Motion& motion, const std::string& name,
                              std::span<const float> headings, const std::string& file) {
  auto fail = [&](std::string message, const char* field) -> Result<Motion> {
    return Error{file, 0, std::move(message), ErrorCode::kInvalidArgument, field};
  };
  if (name.empty()) return fail("the root bone needs a name", "root_bone");
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c <= 0x20 || c == 0x7F)
      return fail("the root bone's name '" + name + "' holds a space or a control character",
                  "root_bone");
  }
  if (motion.skeleton.find(name))
    return fail("the skeleton already has a joint named '" + name + "'", "root_bone");
  if (motion.joint_count() == 0 || !motion.skeleton.has_position_channels[0])
    return fail("the motion's root has no position channels to move onto a root bone", "motion");
  if (headings.size() != static_cast<std::size_t>(motion.frame_count))
    return fail("expected one heading per frame (" + std::to_string(motion.frame_count) +
                    "), got " + std::to_string(headings.size()),
                "headings");
  for (const float h : headings)
    if (!std::isfinite(h)) return fail("a heading is not finite", "headings");

  Motion out;
  const Skeleton& s = motion.skeleton;
  out.skeleton.add_joint(name, -1, Vec3{}, RotationOrder::kZYX, true);
  for (int j = 0; j < s.joint_count(); ++j) {
    const auto u = static_cast<std::size_t>(j);
    // The hips keep position channels: their height and sway are theirs.
    out.skeleton.add_joint(s.names[u], s.parents[u] + 1, s.offsets[u], s.rotation_orders[u],
                           j == 0 || s.has_position_channels[u]);
  }
  for (const EndSite& e : s.end_sites) out.skeleton.end_sites.push_back({e.joint + 1, e.offset});
  out.frame_time = motion.frame_time;
  out.source = motion.source;
  out.resize(motion.frame_count);
  for (int f = 0; f < motion.frame_count; ++f) {
    const auto rot = motion.frame_rotations(f);
    const auto tr = motion.frame_translations(f);
    auto rot_out = out.frame_rotations(f);
    auto tr_out = out.frame_translations(f);
    const Quat yaw =
        quat_from_axis_angle({0.0f, 1.0f, 0.0f}, headings[static_cast<std::size_t>(f)]);
    const Vec3 floor{tr[0].x, 0.0f, tr[0].z};
    rot_out[0] = yaw;
    tr_out[0] = floor;
    rot_out[1] = normalize(conjugate(yaw) * rot[0]);
    tr_out[1] = rotate(conjugate(yaw), tr[0] - floor);
    for (int j = 1; j < motion.joint_count(); ++j) {
      rot_out[static_cast<std::size_t>(j + 1)] = rot[static_cast<std::size_t>(j)];
      tr_out[static_cast<std::size_t>(j + 1)] = tr[static_cast<std::size_t>(j)];
    }
  }
  return out;
}

}  // namespace fg
