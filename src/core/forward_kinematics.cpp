#include "fatgraph/core/forward_kinematics.h"

#include "fatgraph/core/assert.h"

namespace fg {

void forward_kinematics(const Skeleton& skeleton, std::span<const Quat> local_rotations,
                        std::span<const Vec3> local_translations, std::span<Transform> out) {
  const int n = skeleton.joint_count();
  FG_ASSERT(local_rotations.size() >= static_cast<std::size_t>(n) &&
                local_translations.size() >= static_cast<std::size_t>(n) &&
                out.size() >= static_cast<std::size_t>(n),
            "forward_kinematics needs joint_count rotations, translations and outputs");
  // Depth-first order means every parent is final before its children.
  for (int j = 0; j < n; ++j) {
    const Transform local{local_rotations[j], local_translations[j]};
    const int p = skeleton.parents[static_cast<std::size_t>(j)];
    out[j] = p < 0 ? local : out[p] * local;
  }
}

void forward_kinematics(const Motion& motion, int frame, std::span<Transform> out) {
  forward_kinematics(motion.skeleton, motion.frame_rotations(frame),
                     motion.frame_translations(frame), out);
}

void global_positions(const Motion& motion, std::span<Vec3> out, std::span<Transform> scratch) {
  const int n = motion.joint_count();
  FG_ASSERT(
      out.size() >= static_cast<std::size_t>(motion.frame_count) * static_cast<std::size_t>(n),
      "global_positions needs frame_count * joint_count outputs");
  for (int f = 0; f < motion.frame_count; ++f) {
    forward_kinematics(motion, f, scratch);
    Vec3* row = out.data() + static_cast<std::size_t>(f) * n;
    for (int j = 0; j < n; ++j) row[j] = scratch[j].translation;
  }
}

void end_site_positions(const Skeleton& skeleton, std::span<const Transform> globals,
                        std::span<Vec3> out) {
  FG_ASSERT(out.size() >= skeleton.end_sites.size(),
            "end_site_positions needs one output per end site");
  for (std::size_t e = 0; e < skeleton.end_sites.size(); ++e) {
    const EndSite& site = skeleton.end_sites[e];
    out[e] = transform_point(globals[site.joint], site.offset);
  }
}

}  // namespace fg
