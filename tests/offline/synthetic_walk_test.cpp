#include "fatgraph/offline/synthetic_walk.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "fatgraph/core/body_scale.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"

namespace fg {
namespace {

std::vector<Vec3> positions(const Motion& m) {
  std::vector<Vec3> out(static_cast<std::size_t>(m.frame_count) * m.joint_count());
  std::vector<Transform> scratch(static_cast<std::size_t>(m.joint_count()));
  global_positions(m, out, scratch);
  return out;
}

const SyntheticWalk& walk20() {  // seed 1, 20 steps, 30 fps: shared by most tests
  static const SyntheticWalk w = *generate_synthetic_walk({});
  return w;
}

int joint(const Motion& m, const char* name) { return *m.skeleton.find(name); }

TEST(SyntheticWalk, ValidMotionAndSkeleton) {
  const Motion& m = walk20().motion;
  EXPECT_TRUE(validate_motion(m).ok()) << validate_motion(m).error().message;
  EXPECT_EQ(m.joint_count(), 21);
  EXPECT_EQ(m.skeleton.end_sites.size(), 5u);
  EXPECT_DOUBLE_EQ(m.fps(), 30.0);
  for (const char* name :
       {"Hips", "Spine", "Spine1", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm",
        "LeftHand", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightToeBase"})
    EXPECT_TRUE(m.skeleton.find(name).has_value()) << name;
}

TEST(SyntheticWalk, SameSeedIsBitIdenticalOtherSeedsDiffer) {
  SyntheticWalkOptions o;
  o.steps = 8;
  o.seed = 42;
  const SyntheticWalk a = *generate_synthetic_walk(o), b = *generate_synthetic_walk(o);
  ASSERT_EQ(a.motion.frame_count, b.motion.frame_count);
  for (std::size_t i = 0; i < a.motion.rotations.size(); ++i) {
    const Quat p = a.motion.rotations[i], q = b.motion.rotations[i];
    ASSERT_TRUE(p.w == q.w && p.x == q.x && p.y == q.y && p.z == q.z) << i;
    const Vec3 s = a.motion.translations[i], t = b.motion.translations[i];
    ASSERT_TRUE(s.x == t.x && s.y == t.y && s.z == t.z) << i;
  }
  o.seed = 43;
  const SyntheticWalk c = *generate_synthetic_walk(o);
  EXPECT_NE(c.heel_strikes[4].step_length, a.heel_strikes[4].step_length);
  const int last = std::min(a.motion.frame_count, c.motion.frame_count) - 1;
  const Vec3 pa = a.motion.root_translation(last), pc = c.motion.root_translation(last);
  EXPECT_GT(std::hypot(pa.x - pc.x, pa.z - pc.z), 0.05);
}

TEST(SyntheticWalk, AdultHeightAndMetresDetectedOnImport) {
  const double h = measure_height(walk20().motion);
  EXPECT_GT(h, 1.6);
  EXPECT_LT(h, 1.9);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("fg_walk_import_" + std::to_string(::getpid()) + ".bvh"))
                               .string();
  ASSERT_TRUE(save_bvh(path, walk20().motion));
  auto imported = import_motion(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(imported) << imported.error().to_string();
  EXPECT_TRUE(imported->scale_detected);
  EXPECT_EQ(imported->scale, 1.0);
}

TEST(SyntheticWalk, RestPoseIsNotTheWalkingPose) {
  const Motion& m = walk20().motion;
  const int arm = joint(m, "LeftArm");
  // The rest pose is a T-pose; while walking the arms hang.
  EXPECT_GT(angle_between(m.frame_rotations(0)[static_cast<std::size_t>(arm)], quat_identity()),
            1.2f);
}

TEST(SyntheticWalk, FrameCountFollowsStepsAndCadence) {
  for (const double fps : {30.0, 120.0}) {
    SyntheticWalkOptions o;
    o.steps = 12;
    o.fps = fps;
    const SyntheticWalk w = *generate_synthetic_walk(o);
    const double duration = w.heel_strikes.back().time;
    EXPECT_EQ(w.motion.frame_count, static_cast<int>(std::lround(duration * fps)) + 1);
    EXPECT_GE(w.motion.frame_count, o.steps / o.cadence_max * fps);
    EXPECT_LE(w.motion.frame_count, o.steps / o.cadence_min * fps + 2);
    EXPECT_GE(w.cadence, o.cadence_min);
    EXPECT_LE(w.cadence, o.cadence_max);
  }
}

TEST(SyntheticWalk, HeelStrikesAndCycles) {
  for (const int steps : {2, 3, 20, 21}) {
    SyntheticWalkOptions o;
    o.steps = steps;
    const SyntheticWalk w = *generate_synthetic_walk(o);
    ASSERT_EQ(w.heel_strikes.size(), static_cast<std::size_t>(steps + 1));
    EXPECT_EQ(w.full_cycles, (steps + 1) / 2 - 1);
    EXPECT_EQ(static_cast<int>(w.left_heel_strikes.size()), w.full_cycles + 1);
    EXPECT_EQ(w.right_heel_strikes.front(), 0);
    EXPECT_EQ(w.heel_strikes.back().frame, w.motion.frame_count - 1);
    for (std::size_t i = 0; i < w.heel_strikes.size(); ++i) {
      const SyntheticHeelStrike& h = w.heel_strikes[i];
      EXPECT_EQ(h.left, i % 2 == 1);
      EXPECT_GE(h.step_length, o.step_length_min);
      EXPECT_LE(h.step_length, o.step_length_max);
      EXPECT_LE(std::fabs(h.turn_deg), o.max_turn_deg);
      EXPECT_LT(h.time, h.foot_flat_time);
      EXPECT_LT(h.foot_flat_time, h.toe_off_time);
      if (i > 0) {
        EXPECT_GT(h.frame, w.heel_strikes[i - 1].frame);
      }
    }
  }
}

// At each heel strike the landing foot is ahead of the other along the
// direction of travel: the legs alternate.
TEST(SyntheticWalk, LegsAlternate) {
  const Motion& m = walk20().motion;
  const auto p = positions(m);
  const std::size_t n = static_cast<std::size_t>(m.joint_count());
  const int lf = joint(m, "LeftFoot"), rf = joint(m, "RightFoot");
  for (const SyntheticHeelStrike& h : walk20().heel_strikes) {
    const std::size_t f = static_cast<std::size_t>(h.frame);
    const std::size_t g = static_cast<std::size_t>(std::min(h.frame + 5, m.frame_count - 1));
    const Vec3 dir =
        m.root_translation(static_cast<int>(g)) - m.root_translation(std::max(h.frame - 5, 0));
    const Vec3 lead = p[f * n + static_cast<std::size_t>(h.left ? lf : rf)];
    const Vec3 trail = p[f * n + static_cast<std::size_t>(h.left ? rf : lf)];
    EXPECT_GT((lead.x - trail.x) * dir.x + (lead.z - trail.z) * dir.z, 0.0) << "frame " << h.frame;
  }
}

// The planted foot stays put: the ToeBase joint from foot flat to toe-off
// (it is the pivot of the heel rise) and the heel during the heel rocker.
TEST(SyntheticWalk, StanceFootDoesNotSlide) {
  const Motion& m = walk20().motion;
  const std::size_t n = static_cast<std::size_t>(m.joint_count());
  const auto p = positions(m);
  std::vector<Transform> g(n);
  double worst = 0.0;
  int samples = 0;
  for (const SyntheticHeelStrike& h : walk20().heel_strikes) {
    const int toe = joint(m, h.left ? "LeftToeBase" : "RightToeBase");
    const int first = static_cast<int>(std::ceil(h.foot_flat_time * m.fps()));
    const int last =
        std::min(static_cast<int>(std::floor(h.toe_off_time * m.fps())), m.frame_count - 1);
    for (int f = first + 1; f <= last; ++f) {
      const Vec3 a = p[static_cast<std::size_t>(f - 1) * n + static_cast<std::size_t>(toe)];
      const Vec3 b = p[static_cast<std::size_t>(f) * n + static_cast<std::size_t>(toe)];
      EXPECT_NEAR(b.y, 0.02, 1e-4);  // on the floor
      worst = std::max(worst, std::hypot(b.x - a.x, b.z - a.z) * m.fps());
      ++samples;
    }
    // Heel rocker: the heel contact point under the Foot joint.
    const int foot = joint(m, h.left ? "LeftFoot" : "RightFoot");
    Vec3 prev{};
    for (int f = static_cast<int>(std::ceil(h.time * m.fps()));
         f <= std::min(first, m.frame_count - 1); ++f) {
      forward_kinematics(m, f, g);
      const Vec3 heel =
          transform_point(g[static_cast<std::size_t>(foot)], Vec3{0.0f, -0.075f, -0.05f});
      if (f > static_cast<int>(std::ceil(h.time * m.fps())))
        worst = std::max(worst, std::hypot(heel.x - prev.x, heel.z - prev.z) * m.fps());
      prev = heel;
    }
  }
  EXPECT_GT(samples, 200);
  EXPECT_LT(worst, 1e-3);  // m/s; measured about 3e-5 (float rounding)
}

// Normal-gait knee: about 15-20 degrees in loading response, about 60-70
// in swing, nearly straight before heel strike.
TEST(SyntheticWalk, KneeFlexionLooksLikeWalking) {
  const Motion& m = walk20().motion;
  const std::size_t knee = static_cast<std::size_t>(joint(m, "LeftLeg"));
  const auto& left = walk20().left_heel_strikes;
  for (std::size_t c = 0; c + 1 < left.size(); ++c) {
    double loading = 0.0, swing = 0.0;
    const int len = left[c + 1] - left[c];
    for (int f = left[c]; f < left[c + 1]; ++f) {
      const double deg =
          angle_between(m.frame_rotations(f)[knee], quat_identity()) * 180.0 / 3.14159265358979;
      if (f - left[c] < len / 4) loading = std::max(loading, deg);
      if (f - left[c] > len / 2) swing = std::max(swing, deg);
    }
    EXPECT_GT(loading, 12.0);
    EXPECT_LT(loading, 25.0);
    EXPECT_GT(swing, 55.0);
    EXPECT_LT(swing, 75.0);
  }
}

TEST(SyntheticWalk, BvhRoundTripKeepsJointPositions) {
  const Motion& m = walk20().motion;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("fg_walk_roundtrip_" + std::to_string(::getpid()) + ".bvh"))
                               .string();
  ASSERT_TRUE(save_bvh(path, m));
  auto back = read_bvh(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(back) << back.error().to_string();
  ASSERT_EQ(back->frame_count, m.frame_count);
  ASSERT_EQ(back->joint_count(), m.joint_count());
  const auto a = positions(m), b = positions(*back);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max<double>(worst, length(a[i] - b[i]));
  EXPECT_LT(worst, 1e-5);
}

TEST(SyntheticWalk, RefusesAbsurdOptions) {
  const auto refused = [](SyntheticWalkOptions o, const std::string& word) {
    auto r = generate_synthetic_walk(o);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find(word), std::string::npos) << r.error().to_string();
  };
  SyntheticWalkOptions o;
  o.steps = 1;
  refused(o, "steps");
  o.steps = 100'001;
  refused(o, "steps");
  o = {};
  o.fps = 0.0;
  refused(o, "fps");
  o.fps = std::nan("");
  refused(o, "fps");
  o = {};
  o.step_length_min = 0.9;
  refused(o, "step length");
  o = {};
  o.cadence_max = 5.0;
  refused(o, "cadence");
  o = {};
  o.max_turn_deg = -1.0;
  refused(o, "turn");
  o = {};
  o.steps = 100'000;
  o.fps = 120.0;
  refused(o, "frames");
  EXPECT_TRUE(validate_synthetic_walk_options({}));
}

TEST(SyntheticWalk, StraightWalkWithoutTurns) {
  SyntheticWalkOptions o;
  o.steps = 10;
  o.max_turn_deg = 0.0;
  const SyntheticWalk w = *generate_synthetic_walk(o);
  // Both ends are right heel strikes, so the root covers the footprints' distance.
  const Vec3 d = w.motion.root_translation(w.motion.frame_count - 1) - w.motion.root_translation(0);
  EXPECT_LT(std::fabs(d.x), 0.02);
  EXPECT_NEAR(d.z, w.distance, 0.1);
}

}  // namespace
}  // namespace fg
