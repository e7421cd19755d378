// The body root and joints fixed in the world: tiny skeletons whose answer
// is known by construction, and real clips with a static root added above
// their hips.
#include "fatgraph/core/body_root.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"
#include "static_root_bvh.h"
#include "test_paths.h"

namespace fg {
namespace {

constexpr int kFrames = 20;

// A stick figure under `static_roots` joints that never move (each the only
// child of the one above, the first `static_offset` away from the origin
// with a constant 40° yaw), with Hips walking along +X and swinging a leg.
Motion figure(int static_roots, Vec3 static_offset = {}) {
  Motion m;
  int parent = -1;
  for (int r = 0; r < static_roots; ++r)
    parent = m.skeleton.add_joint("Static" + std::to_string(r), parent,
                                  r == 0 ? static_offset : Vec3{}, RotationOrder::kZYX, true);
  const int hips = m.skeleton.add_joint("Hips", parent, {}, RotationOrder::kZYX, true);
  const int spine = m.skeleton.add_joint("Spine", hips, {0, 0.3f, 0});
  m.skeleton.add_joint("Head", spine, {0, 0.4f, 0});
  const int leg = m.skeleton.add_joint("Leg", hips, {0.1f, -0.45f, 0});
  m.skeleton.add_joint("Foot", leg, {0, -0.45f, 0});
  m.skeleton.end_sites.push_back({hips + 2, {0, 0.2f, 0}});
  m.resize(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    if (static_roots > 0) m.frame_rotations(f)[0] = quat_from_axis_angle({0, 1, 0}, 0.7f);
    m.frame_translations(f)[static_cast<std::size_t>(hips)] = {0.05f * static_cast<float>(f), 0.95f,
                                                               0};
    m.frame_rotations(f)[static_cast<std::size_t>(leg)] =
        quat_from_axis_angle({1, 0, 0}, 0.3f * std::sin(0.5f * static_cast<float>(f)));
  }
  return m;
}

TEST(BodyRoot, MovingRootIsTheBodyRoot) {
  const Motion m = figure(0);
  EXPECT_EQ(find_body_root(m), 0);
  for (bool fixed : joints_fixed_in_world(m)) EXPECT_FALSE(fixed);
}

TEST(BodyRoot, StaticRootWithOneChildHandsOverToIt) {
  const Motion m = figure(1);
  EXPECT_EQ(find_body_root(m), 1);
  const std::vector<bool> fixed = joints_fixed_in_world(m);
  EXPECT_TRUE(fixed[0]);
  for (std::size_t j = 1; j < fixed.size(); ++j) EXPECT_FALSE(fixed[j]) << j;
  // A constant pose away from the origin is just as static.
  const Motion away = figure(1, {3.0f, -0.5f, 7.0f});
  EXPECT_EQ(find_body_root(away), 1);
  EXPECT_TRUE(joints_fixed_in_world(away)[0]);
}

TEST(BodyRoot, StaticRootWithTwoChildrenStaysTheBodyRoot) {
  const Motion m = figure(1);
  // A second, static child beside the hips (a reference marker).
  Motion with;
  with.skeleton = m.skeleton;
  with.skeleton.add_joint("Marker", 0, {0.5f, 0, 0});
  with.resize(kFrames);
  for (int f = 0; f < kFrames; ++f)
    for (int j = 0; j < m.joint_count(); ++j) {
      with.frame_rotations(f)[static_cast<std::size_t>(j)] =
          m.frame_rotations(f)[static_cast<std::size_t>(j)];
      with.frame_translations(f)[static_cast<std::size_t>(j)] =
          m.frame_translations(f)[static_cast<std::size_t>(j)];
    }
  EXPECT_EQ(find_body_root(with), 0);
  const std::vector<bool> fixed = joints_fixed_in_world(with);
  EXPECT_TRUE(fixed[0]);
  EXPECT_TRUE(fixed.back());  // the marker is fixed too, whatever the body root
  EXPECT_FALSE(fixed[1]);
}

TEST(BodyRoot, ChainOfStaticRootsIsWalkedDown) {
  const Motion m = figure(2, {1.0f, 0, 0});
  EXPECT_EQ(find_body_root(m), 2);
  const std::vector<bool> fixed = joints_fixed_in_world(m);
  EXPECT_TRUE(fixed[0]);
  EXPECT_TRUE(fixed[1]);
  EXPECT_FALSE(fixed[2]);
}

TEST(BodyRoot, RootThatOnlyTurnsAboveTheHipsIsARootBone) {
  // Position fixed but rotation animated: it carries the body's facing, as
  // a game rig's root bone does, and its one child branches (the hips): the
  // hips are the body, their world transform holding the root's turn.
  Motion m = figure(1);
  for (int f = 0; f < kFrames; ++f)
    m.frame_rotations(f)[0] = quat_from_axis_angle({0, 1, 0}, 0.1f * static_cast<float>(f));
  EXPECT_EQ(find_body_root(m), 1);
  EXPECT_TRUE(joints_fixed_in_world(m)[0]);
  // A turning root whose child does not branch is the body itself.
  Motion chain = m;
  chain.skeleton.parents[4] = 2;  // the leg hangs from the spine: the hips do not branch
  EXPECT_EQ(find_body_root(chain), 0);
}

TEST(BodyRoot, ARootBoneThatCarriesThePathHandsOverToTheHips) {
  // Unreal's root, iClone's RL_BoneRoot: it moves, the hips below it only turn.
  Motion m = figure(1);
  for (int f = 0; f < kFrames; ++f) {
    m.frame_translations(f)[0] = {0.05f * static_cast<float>(f), 0.0f, 0.0f};
    m.frame_translations(f)[1] = {0.0f, 0.95f, 0.0f};
  }
  EXPECT_EQ(find_body_root(m), 1);
}

TEST(BodyRoot, JointThatTurnsBeforeItMovesIsNotFixed) {
  // Hips turn in frame 1 but start to travel only in frame 2.
  Motion m = figure(0);
  m.frame_translations(1)[0] = m.frame_translations(0)[0];
  m.frame_rotations(1)[0] = quat_from_axis_angle({0, 1, 0}, 0.2f);
  EXPECT_EQ(find_body_root(m), 0);
  EXPECT_FALSE(joints_fixed_in_world(m)[0]);
}

TEST(BodyRoot, FrozenClipHasNoScaffolding) {
  Motion m = figure(1);
  for (int f = 1; f < kFrames; ++f) {
    for (int j = 0; j < m.joint_count(); ++j) {
      m.frame_rotations(f)[static_cast<std::size_t>(j)] =
          m.frame_rotations(0)[static_cast<std::size_t>(j)];
      m.frame_translations(f)[static_cast<std::size_t>(j)] =
          m.frame_translations(0)[static_cast<std::size_t>(j)];
    }
  }
  EXPECT_EQ(find_body_root(m), 0);
  for (bool fixed : joints_fixed_in_world(m)) EXPECT_FALSE(fixed);
  EXPECT_EQ(find_body_root(slice_frames(figure(1), 0, 1)), 0);
}

TEST(BodyRoot, HeightIgnoresAStaticRootFarBelow) {
  // The static root 5 m under the floor would otherwise be the lowest point.
  EXPECT_NEAR(measure_height(figure(1, {0, -5.0f, 0})), measure_height(figure(0)), 1e-5);
  EXPECT_GT(measure_height(figure(0)), 1.7);  // head end site at 1.85 m, foot near the floor
  EXPECT_LT(measure_height(figure(0)), 1.85);
}

// Real clips with a static root added: the body root is the file's Hips, the
// height is the original's, and every body joint lands where it did.
void expect_same_body(const std::string& relative, const std::string& root_values) {
  const std::string path = test::mocap_dir() + "/" + relative;
  ImportOptions io;
  io.fps = 30.0;
  auto original = import_motion(path, io);
  ASSERT_TRUE(original) << original.error().to_string();
  auto wrapped = test::import_with_static_root(path, root_values, io);
  ASSERT_TRUE(wrapped) << wrapped.error().to_string();
  const Motion& a = original->motion;
  const Motion& b = wrapped->motion;
  ASSERT_EQ(b.joint_count(), a.joint_count() + 1);
  ASSERT_EQ(b.frame_count, a.frame_count);
  EXPECT_EQ(find_body_root(a), 0);
  EXPECT_EQ(find_body_root(b), 1);
  EXPECT_EQ(b.skeleton.names[1], a.skeleton.names[0]);
  const std::vector<bool> fixed = joints_fixed_in_world(b);
  EXPECT_TRUE(fixed[0]);
  for (std::size_t j = 1; j < fixed.size(); ++j) EXPECT_FALSE(fixed[j]) << b.skeleton.names[j];
  EXPECT_DOUBLE_EQ(wrapped->scale, original->scale);
  EXPECT_NEAR(wrapped->height_m, original->height_m, 1e-6);
  std::printf("%s + static root (%s): body root %s, height %.6f m vs %.6f m\n", relative.c_str(),
              root_values.c_str(), b.skeleton.names[1].c_str(), wrapped->height_m,
              original->height_m);
}

TEST(BodyRoot, RealClipsUnderAStaticRootAtTheOrigin) {
  FG_REQUIRE_MOCAP();
  expect_same_body("walk/cmu_cgspeed/144_03.bvh", "0 0 0 0 0 0");
  expect_same_body("walk/cmu69_snu_retarget/69_06_1.bvh", "0 0 0 0 0 0");
}

TEST(BodyRoot, RealClipsUnderAStaticRootAwayFromTheOrigin) {
  FG_REQUIRE_MOCAP();
  // Z X Y rotation order: a 30° yaw, and a shift in every direction.
  expect_same_body("walk/cmu_cgspeed/144_03.bvh", "10 -3 25 0 0 30");
  expect_same_body("walk/cmu69_snu_retarget/69_06_1.bvh", "120 -40 -250 0 0 30");
}

}  // namespace
}  // namespace fg
