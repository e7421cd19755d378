#include "fatgraph/io/resample.h"

#include <algorithm>
#include <cmath>

#include "fatgraph/core/assert.h"
#include "fatgraph/core/frame_count.h"

namespace fg {

void sample_pose(const Motion& m, double t, std::span<Quat> rotations,
                 std::span<Vec3> translations) {
  const int n = m.joint_count();
  const double last = std::max(0, m.frame_count - 1);
  const double x = std::clamp(t / m.frame_time, 0.0, last);
  const int f0 = static_cast<int>(std::floor(x));
  const int f1 = std::min(f0 + 1, m.frame_count - 1);
  const float u = static_cast<float>(x - f0);
  const auto r0 = m.frame_rotations(f0), r1 = m.frame_rotations(f1);
  const auto t0 = m.frame_translations(f0), t1 = m.frame_translations(f1);
  for (int j = 0; j < n; ++j) {
    rotations[j] = slerp(r0[j], r1[j], u);
    translations[j] = lerp(t0[j], t1[j], u);
  }
}

Motion resample(const Motion& m, double fps) {
  FG_ASSERT(fps > 0.0 && std::isfinite(fps), "resample: the rate must be positive and finite");
  Motion out;
  out.skeleton = m.skeleton;
  out.source = m.source;
  out.frame_time = 1.0 / fps;
  if (m.frame_count == 0) return out;
  // Counted with a tolerance for float error (frame_count.h), so that e.g.
  // 120 -> 30 fps of 4479 frames gives exactly 1120 frames and not one fewer.
  const double span = (m.frame_count - 1) * m.frame_time;
  const int frames = static_cast<int>(frame_count_for(span, fps));
  out.resize(frames);
  for (int f = 0; f < frames; ++f)
    sample_pose(m, f * out.frame_time, out.frame_rotations(f), out.frame_translations(f));
  return out;
}

}  // namespace fg
