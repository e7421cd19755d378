// Left/right mirroring: partners by name and by structure, the plane from
// the rest pose, forward kinematics of a mirrored frame equal to the
// reflection of the original's, refusals of rigs that are not symmetric,
// and on every shared corpus a mirrored take that turns the other way.
#include "fatgraph/io/mirror.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"
#include "test_paths.h"
#include "test_positions.h"

namespace fg {
namespace {

Vec3 reflect(Vec3 v, Vec3 n) { return v - n * (2.0f * dot(v, n)); }

std::vector<Vec3> positions(const Motion& m, int f) { return test::frame_positions(m, f); }

// The plane mirror.h promises: x = 0.
Vec3 image(Vec3 p) { return reflect(p, Vec3{1.0f, 0.0f, 0.0f}); }

// Frames whose every rotation and translation component equals the
// other's (== on floats: bit for bit but for the sign of a zero).
int frames_not_bit_exact(const Motion& a, const Motion& b) {
  int differ = 0;
  for (int f = 0; f < a.frame_count; ++f) {
    bool same = true;
    for (std::size_t j = 0; j < static_cast<std::size_t>(a.joint_count()); ++j) {
      const Quat p = a.frame_rotations(f)[j], q = b.frame_rotations(f)[j];
      const Vec3 s = a.frame_translations(f)[j], t = b.frame_translations(f)[j];
      same = same && p.w == q.w && p.x == q.x && p.y == q.y && p.z == q.z && s.x == t.x &&
             s.y == t.y && s.z == t.z;
    }
    differ += same ? 0 : 1;
  }
  return differ;
}

// A symmetric body facing +Z with its left along +X, whose two shoulders
// are named unlike each other (as SNU's "LeftShoulder1" and
// "RightShoulder"), and random frames.
Motion symmetric_body(int frames) {
  Motion m;
  Skeleton& s = m.skeleton;
  s.add_joint("Hips", -1, {0.0f, 0.9f, 0.0f}, RotationOrder::kZYX, true);
  s.add_joint("LeftUpLeg", 0, {0.1f, -0.05f, 0.0f});
  s.add_joint("LeftLeg", 1, {0.0f, -0.42f, 0.01f});
  s.add_joint("RightUpLeg", 0, {-0.1f, -0.05f, 0.0f});
  s.add_joint("RightLeg", 3, {0.0f, -0.42f, 0.01f});
  s.add_joint("Spine", 0, {0.0f, 0.2f, -0.02f});
  s.add_joint("LeftShoulder1", 5, {0.08f, 0.25f, 0.0f});
  s.add_joint("RightShoulder", 5, {-0.08f, 0.25f, 0.0f});
  s.add_joint("lhand", 6, {0.3f, -0.1f, 0.05f});
  s.add_joint("rhand", 7, {-0.3f, -0.1f, 0.05f});
  s.add_joint("Head", 5, {0.0f, 0.35f, 0.0f});
  m.resize(frames);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int f = 0; f < frames; ++f) {
    for (Quat& q : m.frame_rotations(f))
      q = quat_from_axis_angle(normalize(Vec3{u(rng), u(rng), u(rng)}), 1.2f * u(rng));
    m.frame_translations(f)[0] = {2.0f * u(rng), 0.9f + 0.1f * u(rng), 3.0f * u(rng)};
  }
  return m;
}

TEST(Mirror, PartnersByNameAndByStructureAndThePlaneFromTheRestPose) {
  const Motion m = symmetric_body(1);
  auto pairs = find_mirror_pairs(m.skeleton, "body");
  ASSERT_TRUE(pairs) << pairs.error().to_string();
  EXPECT_EQ(pairs->partner, (std::vector<int>{0, 3, 4, 1, 2, 5, 7, 6, 9, 8, 10}));
  EXPECT_EQ(pairs->pairs, 4);
  EXPECT_EQ(pairs->left_hip, 1);
  EXPECT_EQ(pairs->right_hip, 3);
  for (const Quat& b : pairs->turn) EXPECT_NEAR(b.w, 1.0f, 1e-6f);  // symmetric at rest
}

TEST(Mirror, ForwardKinematicsOfTheMirrorIsTheReflectionAndTwiceIsTheOriginal) {
  const Motion m = symmetric_body(50);
  auto pairs = find_mirror_pairs(m.skeleton, "body");
  ASSERT_TRUE(pairs) << pairs.error().to_string();
  const Motion mirrored = mirror_motion(m, *pairs);
  EXPECT_EQ(mirrored.frame_count, m.frame_count);
  EXPECT_EQ(mirrored.skeleton.names, m.skeleton.names);
  const Motion back = mirror_motion(mirrored, *pairs);
  EXPECT_TRUE(pairs->exact);
  EXPECT_EQ(frames_not_bit_exact(back, m), 0) << "mirrored twice";
  double worst = 0.0, worst_back = 0.0;
  for (int f = 0; f < m.frame_count; ++f) {
    const std::vector<Vec3> p = positions(m, f), q = positions(mirrored, f), r = positions(back, f);
    for (std::size_t j = 0; j < p.size(); ++j) {
      const auto k = static_cast<std::size_t>(pairs->partner[j]);
      worst = std::max(worst, double(length(q[j] - image(p[k]))));
      worst_back = std::max(worst_back, double(length(r[j] - p[j])));
    }
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(worst_back, 1e-5);
}

TEST(Mirror, RigsThatAreNotSymmetricAreRefusedNamingTheJoints) {
  Motion m = symmetric_body(1);
  Skeleton lopsided = m.skeleton;
  lopsided.offsets[2] = {0.0f, -0.6f, 0.01f};  // one shin 18 cm longer
  auto r = find_mirror_pairs(lopsided, "lopsided.bvh");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().file, "lopsided.bvh");
  EXPECT_NE(r.error().message.find("the bones of 'LeftLeg' and 'RightLeg' differ"),
            std::string::npos)
      << r.error().message;

  Skeleton tail = m.skeleton;
  tail.add_joint("Tail", 0, {0.3f, 0.0f, -0.2f});  // off the plane, alone
  r = find_mirror_pairs(tail, "tail.bvh");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("the bones below 'Hips' are not the mirror image"),
            std::string::npos)
      << r.error().message;

  Skeleton chain;
  chain.add_joint("root", -1, {0.0f, 1.0f, 0.0f}, RotationOrder::kZYX, true);
  chain.add_joint("a", 0, {0.0f, 0.5f, 0.0f});
  r = find_mirror_pairs(chain, "chain.bvh");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no left/right pair of joints"), std::string::npos);
}

// The facing of the body from its hip line (right hip to left hip, turned
// a quarter about +Y), unwrapped over the frames; the turn from first to last.
double turn_over_clip(const Motion& m, int left_hip, int right_hip) {
  double total = 0.0, last = 0.0;
  for (int f = 0; f < m.frame_count; ++f) {
    const std::vector<Vec3> p = positions(m, f);
    const Vec3 across =
        p[static_cast<std::size_t>(left_hip)] - p[static_cast<std::size_t>(right_hip)];
    const double a = std::atan2(double(across.z), double(across.x));
    if (f > 0) total += std::remainder(a - last, 2.0 * 3.14159265358979);
    last = a;
  }
  return total;
}

// Every shared corpus: the first take of each folder mirrors (its rig is
// symmetric to kMirrorTolerance), forward kinematics of the mirror lies
// within 2.5% of a 1.7 m height of the reflection at every 10th frame
// (captured bones differ a little side to side; exact turns copy the
// partner's angles onto them, 3.7 cm off on 124_07's toes, fitted ones 2.6),
// it turns the other way by the same angle within 1 degree, and mirrored
// twice it is the take again: bit for bit with exact turns, to float
// rounding with fitted ones.
TEST(Mirror, EverySharedCorpusMirrorsAndTurnsTheOtherWay) {
  FG_REQUIRE_MOCAP();
  int corpora = 0, exact_corpora = 0;
  for (const std::string kind : {"walk", "sneak", "batting", "kicks"}) {
    for (const auto& entry : std::filesystem::directory_iterator(test::mocap_dir() + "/" + kind)) {
      if (!entry.is_directory()) continue;
      std::vector<std::string> files = test::files_with_extension(entry.path().string(), ".bvh");
      if (files.empty()) files = test::files_with_extension(entry.path().string(), ".amc");
      if (files.empty()) continue;
      SCOPED_TRACE(files.front());
      ImportOptions o;
      o.fps = 30.0;
      auto imported = import_motion(files.front(), o);
      ASSERT_TRUE(imported) << imported.error().to_string();
      const Motion& m = imported->motion;
      auto pairs = find_mirror_pairs(m.skeleton, files.front());
      ASSERT_TRUE(pairs) << pairs.error().to_string();
      EXPECT_GE(pairs->pairs, 6);  // hips to toes on both legs at least
      const Motion mirrored = mirror_motion(m, *pairs);
      double worst = 0.0;
      for (int f = 0; f < m.frame_count; f += 10) {
        const std::vector<Vec3> p = positions(m, f), q = positions(mirrored, f);
        for (std::size_t j = 0; j < p.size(); ++j) {
          const auto k = static_cast<std::size_t>(pairs->partner[j]);
          worst = std::max(worst, double(length(q[j] - image(p[k]))));
        }
      }
      EXPECT_LT(worst, 0.025 * 1.7) << "largest distance from the reflection, metres";
      const int left = pairs->left_hip, right = pairs->right_hip;
      ASSERT_GE(left, 0);
      const std::string& left_name = m.skeleton.names[static_cast<std::size_t>(left)];
      EXPECT_TRUE(left_name.find("Left") != std::string::npos || left_name.front() == 'l' ||
                  left_name.front() == 'L')
          << left_name;
      const double turn = turn_over_clip(m, left, right);
      const double mirrored_turn = turn_over_clip(mirrored, left, right);
      std::printf("%s: %d pairs, turns %.1f deg, mirrored %.1f deg, %.2g m from the reflection\n",
                  files.front().c_str(), pairs->pairs, turn * 57.2958, mirrored_turn * 57.2958,
                  worst);
      EXPECT_NEAR(mirrored_turn, -turn, 1.0 / 57.2958);
      // Mirrored twice: the original again, rolls and all.
      const Motion back = mirror_motion(mirrored, *pairs);
      double back_angle = 0.0, back_distance = 0.0;
      for (int f = 0; f < m.frame_count; ++f) {
        const std::vector<Vec3> p = positions(m, f), r = positions(back, f);
        for (std::size_t j = 0; j < p.size(); ++j) {
          back_angle =
              std::max(back_angle,
                       double(angle_between(back.frame_rotations(f)[j], m.frame_rotations(f)[j])));
          back_distance = std::max(back_distance, double(length(r[j] - p[j])));
        }
      }
      const int inexact = frames_not_bit_exact(back, m);
      std::printf("  mirrored twice: %s turns, %d of %d frames not bit-exact, %.2g rad, %.2g m\n",
                  pairs->exact ? "exact" : "fitted", inexact, m.frame_count, back_angle,
                  back_distance);
      if (pairs->exact) {
        EXPECT_EQ(inexact, 0) << "mirrored twice";
        ++exact_corpora;
      }
      EXPECT_LT(back_angle, 1e-5) << "mirrored twice, radians";
      EXPECT_LT(back_distance, 1e-5) << "mirrored twice, metres";
      ++corpora;
    }
  }
  EXPECT_GE(corpora, 9);
  // CMU's and SNU's tennis rigs are symmetric at rest to kMirrorExactTolerance
  // and mirror exactly; SNU's walks and kicks and HDM05's rig keep fitted
  // turns.
  EXPECT_GE(exact_corpora, 4);
}

// SNU's rigs give each side's bones their own rest axes, so the bones'
// positions leave the roll about a lone bone (an upper arm, a shin) open;
// the roll the rig itself uses is taken. Measured on a walk of CMU 69 (SNU's
// rig): every joint of the mirror turns, on average over the take, as
// little away from the same joint of the original as the original's two
// sides differ from each other (a quarter turn off would be 1.6 rad).
TEST(Mirror, LoneBonesOfRigsWithTheirOwnRestAxesRollAsTheRigDoes) {
  FG_REQUIRE_MOCAP();
  ImportOptions o;
  o.fps = 30.0;
  auto imported = import_motion(test::mocap_dir() + "/walk/cmu69_snu_retarget/69_06_1.bvh", o);
  ASSERT_TRUE(imported) << imported.error().to_string();
  const Motion& m = imported->motion;
  auto pairs = find_mirror_pairs(m.skeleton, "69_06_1.bvh");
  ASSERT_TRUE(pairs) << pairs.error().to_string();
  int lone = 0;
  for (const Vec3& a : pairs->twist_axis) lone += length(a) > 0.5f;
  EXPECT_GT(lone, 0);  // this rig has lone bones with their own axes
  // The largest mean angle over the take between a joint's local rotation
  // in `other` and in the original.
  auto farthest = [&](const Motion& other, std::string& joint) {
    double worst = 0.0;
    for (int j = 1; j < m.joint_count(); ++j) {
      double sum = 0.0;
      for (int f = 0; f < m.frame_count; ++f)
        sum += angle_between(other.frame_rotations(f)[static_cast<std::size_t>(j)],
                             m.frame_rotations(f)[static_cast<std::size_t>(j)]);
      if (sum / m.frame_count > worst) {
        worst = sum / m.frame_count;
        joint = m.skeleton.names[static_cast<std::size_t>(j)];
      }
    }
    return worst;
  };
  std::string joint, guessed_joint;
  const double fitted = farthest(mirror_motion(m, *pairs), joint);
  MirrorPairs guessed = *pairs;  // the smallest turn onto the bone, no roll taken
  for (Vec3& a : guessed.twist_axis) a = Vec3{};
  const double unfitted = farthest(mirror_motion(m, guessed), guessed_joint);
  std::printf(
      "mirror vs original local rotations, largest mean: %.3f rad (%s); %.3f rad (%s) "
      "without the roll\n",
      fitted, joint.c_str(), unfitted, guessed_joint.c_str());
  EXPECT_LT(fitted, 0.8) << joint;
  EXPECT_GT(unfitted, fitted + 0.5);
}

// The turning walk of CMU 16 (a left turn of 90 degrees and more): mirrored,
// the same turn to the right within 1 degree.
TEST(Mirror, ATurningWalkTurnsTheOtherWayByTheSameAngle) {
  FG_REQUIRE_MOCAP();
  ImportOptions o;
  o.fps = 30.0;
  auto imported = import_motion(test::mocap_dir() + "/walk/cmu16_snu_retarget/16_28_1.bvh", o);
  ASSERT_TRUE(imported) << imported.error().to_string();
  const Motion& m = imported->motion;
  auto pairs = find_mirror_pairs(m.skeleton, "16_28_1.bvh");
  ASSERT_TRUE(pairs) << pairs.error().to_string();
  const int left = *m.skeleton.find("LeftUpLeg"), right = *m.skeleton.find("RightUpLeg");
  EXPECT_EQ(pairs->partner[static_cast<std::size_t>(left)], right);
  const Motion mirrored = mirror_motion(m, *pairs);
  const double turn = turn_over_clip(m, left, right);
  const double mirrored_turn = turn_over_clip(mirrored, left, right);
  EXPECT_GT(std::fabs(turn), 60.0 / 57.2958);
  EXPECT_NEAR(mirrored_turn, -turn, 1.0 / 57.2958);
  EXPECT_EQ(mirrored.source, m.source + "~m");
}

}  // namespace
}  // namespace fg

namespace fg {
namespace {

TEST(Mirror, ARigWhoseNamesSayNoSideIsPairedThroughAJointMap) {
  FG_REQUIRE_MOCAP();
  auto imported = import_motion(test::mocap_dir() + "/walk/cmu16_snu_retarget/16_28_1.bvh");
  ASSERT_TRUE(imported) << imported.error().to_string();
  const Motion& original = imported->motion;
  auto expected = find_mirror_pairs(original.skeleton, "original");
  ASSERT_TRUE(expected) << expected.error().to_string();
  // The same rig with its joints numbered: no name says a side.
  Motion numbered = original;
  JointMap map;
  for (int j = 0; j < numbered.joint_count(); ++j) {
    const std::string name = "J" + std::to_string(j);
    map.entries.push_back({name, original.skeleton.names[static_cast<std::size_t>(j)], j + 1});
    numbered.skeleton.names[static_cast<std::size_t>(j)] = name;
  }
  auto unnamed = find_mirror_pairs(numbered.skeleton, "numbered");
  ASSERT_FALSE(unnamed);
  EXPECT_EQ(unnamed.error().file, "numbered");
  auto paired = find_mirror_pairs(numbered.skeleton, "numbered", map);
  ASSERT_TRUE(paired) << paired.error().to_string();
  EXPECT_EQ(paired->partner, expected->partner);
  EXPECT_EQ(paired->pairs, expected->pairs);
  // Mirrored through the map, the motion is the original's mirror.
  const Motion a = mirror_motion(original, *expected), b = mirror_motion(numbered, *paired);
  for (int f = 0; f < a.frame_count; f += 5) {
    const std::vector<Vec3> pa = positions(a, f), pb = positions(b, f);
    for (std::size_t j = 0; j < pa.size(); ++j) EXPECT_LT(length(pa[j] - pb[j]), 1e-6f);
  }
  // A map that gives two joints one name is refused, naming the map's field.
  map.entries[1].character_name = map.entries[2].character_name;
  auto clash = find_mirror_pairs(numbered.skeleton, "numbered", map);
  ASSERT_FALSE(clash);
  EXPECT_EQ(clash.error().field, "joint_map");
}

}  // namespace
}  // namespace fg
