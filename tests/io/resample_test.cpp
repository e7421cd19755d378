#include "fatgraph/io/resample.h"

#include <gtest/gtest.h>

namespace fg {
namespace {

Motion ramp(int frames, double fps) {
  Motion m;
  m.skeleton.add_joint("Root", -1, {}, RotationOrder::kZYX, true);
  m.skeleton.add_joint("Arm", 0, {1, 0, 0});
  m.frame_time = 1.0 / fps;
  m.resize(frames);
  for (int f = 0; f < frames; ++f) {
    // Root moves 1 m/s along x; Arm turns 90 deg/s about y.
    const float t = static_cast<float>(f / fps);
    m.frame_translations(f)[0] = {t, 1.0f, 0.0f};
    m.frame_rotations(f)[1] = quat_from_axis_angle({0, 1, 0}, t * 1.5707963f);
  }
  return m;
}

TEST(Resample, DownsampleKeepsDurationAndValues) {
  const Motion m = ramp(121, 120.0);  // exactly one second
  const Motion r = resample(m, 30.0);
  EXPECT_EQ(r.frame_count, 31);
  EXPECT_NEAR(r.fps(), 30.0, 1e-9);
  EXPECT_NEAR(r.root_translation(15).x, 0.5f, 1e-5f);
  EXPECT_NEAR(angle_between(r.frame_rotations(30)[1], quat_from_axis_angle({0, 1, 0}, 1.5707963f)),
              0.0f, 1e-3f);
}

TEST(Resample, UpsampleInterpolatesWithSlerp) {
  const Motion m = ramp(3, 2.0);  // frames at 0, 0.5, 1 s
  const Motion r = resample(m, 8.0);
  EXPECT_EQ(r.frame_count, 9);
  // Halfway between frames 0 and 1 (0.25 s): 22.5 degrees, exactly on the arc.
  EXPECT_NEAR(
      angle_between(r.frame_rotations(2)[1], quat_from_axis_angle({0, 1, 0}, 0.25f * 1.5707963f)),
      0.0f, 1e-3f);
  EXPECT_NEAR(r.root_translation(3).x, 0.375f, 1e-6f);
}

TEST(Resample, CmuCountsStayExact) {
  // 4479 frames at 120 fps -> floor(4478 / 4) + 1 = 1120 frames at 30 fps.
  Motion m = ramp(4479, 120.0);
  EXPECT_EQ(resample(m, 30.0).frame_count, 1120);
}

}  // namespace
}  // namespace fg
