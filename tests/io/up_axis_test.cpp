// Z-up files: telling which way is up, and turning them to Y-up on import.
#include "fatgraph/io/up_axis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "fatgraph/core/body_scale.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"
#include "test_paths.h"

namespace fg {
namespace {

// The clip as a Z-up exporter would write it: the root turned +90° about +X
// (+Y to +Z), the exact inverse of convert_z_up_to_y_up().
Motion to_z_up(Motion m) {
  const float half = std::sqrt(0.5f);
  const Quat turn{half, half, 0.0f, 0.0f};
  for (int f = 0; f < m.frame_count; ++f) {
    Quat& q = m.frame_rotations(f)[0];
    q = normalize(turn * q);
    Vec3& t = m.frame_translations(f)[0];
    t = {t.x, -t.z, t.y};
  }
  return m;
}

double worst_position_gap(const Motion& a, const Motion& b) {
  std::vector<Transform> ga(static_cast<std::size_t>(a.joint_count())),
      gb(static_cast<std::size_t>(b.joint_count()));
  double worst = 0.0;
  for (int f = 0; f < a.frame_count; ++f) {
    forward_kinematics(a, f, ga);
    forward_kinematics(b, f, gb);
    for (std::size_t j = 0; j < ga.size(); ++j)
      worst = std::max(worst, double(length(ga[j].translation - gb[j].translation)));
  }
  return worst;
}

TEST(UpAxis, ConversionTakesZToY) {
  Motion m;
  m.skeleton.add_joint("Hips", -1, {}, RotationOrder::kZYX, true);
  m.skeleton.add_joint("Head", 0, {0, 0, 0.7f});
  m.resize(2);
  m.frame_translations(0)[0] = {1.0f, 2.0f, 0.9f};
  m.frame_translations(1)[0] = {1.5f, 2.0f, 0.9f};
  EXPECT_EQ(detect_up_axis(m), UpAxis::kZ);
  convert_z_up_to_y_up(m);
  EXPECT_EQ(detect_up_axis(m), UpAxis::kY);
  std::vector<Transform> g(2);
  forward_kinematics(m, 0, g);
  EXPECT_NEAR(g[0].translation.x, 1.0f, 1e-6);
  EXPECT_NEAR(g[0].translation.y, 0.9f, 1e-6);
  EXPECT_NEAR(g[0].translation.z, -2.0f, 1e-6);
  EXPECT_NEAR(g[1].translation.y, 1.6f, 1e-6);  // the head 0.7 above the hips
  EXPECT_NEAR(g[1].translation.z, -2.0f, 1e-6);
}

TEST(UpAxis, CannotTellWithoutAHeadOrAnUprightBody) {
  Motion m;
  m.skeleton.add_joint("Hips", -1, {}, RotationOrder::kZYX, true);
  m.skeleton.add_joint("Chest", 0, {0, 0.5f, 0});
  m.resize(2);
  EXPECT_EQ(detect_up_axis(m), std::nullopt);
  m.skeleton.names[1] = "Head";
  EXPECT_EQ(detect_up_axis(m), UpAxis::kY);
  m.skeleton.offsets[1] = {0.5f, 0, 0};  // lying along X
  m.resize(0);
  m.resize(2);
  EXPECT_EQ(detect_up_axis(m), std::nullopt);
}

TEST(UpAxis, RealFilesAreYUp) {
  FG_REQUIRE_MOCAP();
  for (const char* file :
       {"walk/cmu_cgspeed/144_03.bvh", "walk/cmu69_snu_retarget/69_06_1.bvh",
        "batting/snu_tennis/tennis_KangTennisF17.bvh", "misc/cmu_3dsmax_bvh11/131_01.bvh"}) {
    auto m = import_motion(test::mocap_dir() + "/" + file);
    ASSERT_TRUE(m) << m.error().to_string();
    EXPECT_EQ(detect_up_axis(m->motion), UpAxis::kY) << file;
  }
}

// A real clip written Z-up: read as it is it lies on its back (and its unit
// is misjudged); with up = kZ it is the original clip again.
TEST(UpAxis, ZUpFileImportsAsTheOriginal) {
  FG_REQUIRE_MOCAP();
  auto original = import_motion(test::mocap_dir() + "/walk/cmu69_snu_retarget/69_06_1.bvh");
  ASSERT_TRUE(original) << original.error().to_string();
  const Motion z_up = to_z_up(slice_frames(original->motion, 0, 300));
  EXPECT_EQ(detect_up_axis(z_up), UpAxis::kZ);
  std::random_device random;
  const auto path = std::filesystem::temp_directory_path() /
                    ("fatgraph_z_up_" + std::to_string(random()) + ".bvh");
  BvhWriteOptions cm;
  cm.unit_scale = 100.0;  // centimetres, as the source
  ASSERT_TRUE(save_bvh(path.string(), z_up, cm));
  ImportOptions as_z;
  as_z.up = UpAxis::kZ;
  auto read = import_motion(path.string(), as_z);
  auto as_is = import_motion(path.string());
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
  ASSERT_TRUE(as_is) << as_is.error().to_string();
  EXPECT_EQ(detect_up_axis(as_is->motion), UpAxis::kZ);
  ASSERT_TRUE(read) << read.error().to_string();
  const Motion expected = slice_frames(original->motion, 0, 300);
  EXPECT_EQ(read->scale, original->scale);
  EXPECT_NEAR(read->height_m, measure_height(expected), 1e-5);
  EXPECT_EQ(detect_up_axis(read->motion), UpAxis::kY);
  const double gap = worst_position_gap(read->motion, expected);
  std::printf("69_06_1 written Z-up, read with --up z: joints within %.3g m of the original\n",
              gap);
  EXPECT_LT(gap, 1e-5);
}

}  // namespace
}  // namespace fg
