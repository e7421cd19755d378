#include "fatgraph/core/motion.h"

#include <cmath>

#include "fatgraph/core/assert.h"

namespace fg {

void Motion::resize(int frames) {
  const int old = frame_count;
  const std::size_t j = static_cast<std::size_t>(joint_count());
  frame_count = frames;
  rotations.resize(static_cast<std::size_t>(frames) * j, quat_identity());
  translations.resize(static_cast<std::size_t>(frames) * j);
  for (int f = old; f < frames; ++f) {
    auto t = frame_translations(f);
    for (std::size_t k = 0; k < j; ++k) t[k] = skeleton.offsets[k];
  }
}

Status validate_motion(const Motion& m) {
  if (Status s = validate_skeleton(m.skeleton); !s) return s;
  const auto bad = [](std::string message) { return Error{{}, 0, std::move(message)}; };
  if (!(m.frame_time > 0.0) || !std::isfinite(m.frame_time))
    return bad("frame time must be positive");
  if (m.frame_count < 0) return bad("negative frame count");
  const std::size_t expected = static_cast<std::size_t>(m.frame_count) * m.joint_count();
  if (m.rotations.size() != expected || m.translations.size() != expected)
    return bad("motion arrays do not match frames x joints");
  for (std::size_t i = 0; i < expected; ++i) {
    const Quat& q = m.rotations[i];
    const float n = dot(q, q);
    if (!std::isfinite(n) || std::fabs(n - 1.0f) > 1e-3f)
      return bad("rotation at frame " + std::to_string(i / m.joint_count()) +
                 " is not a unit quaternion");
    if (!is_finite(m.translations[i]))
      return bad("translation at frame " + std::to_string(i / m.joint_count()) + " is not finite");
  }
  return Ok{};
}

Motion slice_frames(const Motion& m, int first, int end) {
  FG_ASSERT(0 <= first && first <= end && end <= m.frame_count,
            "slice_frames: 0 <= first <= end <= frame_count");
  Motion out;
  out.skeleton = m.skeleton;
  out.frame_time = m.frame_time;
  out.source = m.source;
  out.frame_count = end - first;
  const std::size_t j = static_cast<std::size_t>(m.joint_count());
  out.rotations.assign(m.rotations.begin() + static_cast<std::ptrdiff_t>(first * j),
                       m.rotations.begin() + static_cast<std::ptrdiff_t>(end * j));
  out.translations.assign(m.translations.begin() + static_cast<std::ptrdiff_t>(first * j),
                          m.translations.begin() + static_cast<std::ptrdiff_t>(end * j));
  return out;
}

namespace {
Vec3 scaled(Vec3 v, double k) {
  return {static_cast<float>(v.x * k), static_cast<float>(v.y * k), static_cast<float>(v.z * k)};
}
}  // namespace

void scale_motion(Motion& m, double factor) {
  for (Vec3& o : m.skeleton.offsets) o = scaled(o, factor);
  for (EndSite& e : m.skeleton.end_sites) e.offset = scaled(e.offset, factor);
  for (Vec3& t : m.translations) t = scaled(t, factor);
}

}  // namespace fg
