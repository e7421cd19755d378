#include "fatgraph/io/bvh_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/core/forward_kinematics.h"

namespace fg {
namespace {

Motion sample_motion() {
  Motion m;
  m.skeleton.add_joint("Hips", -1, {0, 0.9f, 0}, RotationOrder::kZXY, true);
  m.skeleton.add_joint("Spine", 0, {0, 0.2f, 0}, RotationOrder::kXYZ);
  m.skeleton.add_joint("Head", 1, {0, 0.4f, 0.05f}, RotationOrder::kYZX);
  m.skeleton.add_joint("Leg", 0, {0.1f, -0.1f, 0}, RotationOrder::kZYX);
  m.skeleton.end_sites.push_back({2, {0, 0.15f, 0}});
  m.skeleton.end_sites.push_back({3, {0, -0.8f, 0}});
  m.frame_time = 1.0 / 30.0;
  m.resize(20);
  for (int f = 0; f < 20; ++f) {
    auto r = m.frame_rotations(f);
    const float t = static_cast<float>(f);
    for (int j = 0; j < 4; ++j) {
      const float k = static_cast<float>(j);
      r[j] = euler_to_quat({10.0f * k + t, -5.0f * t, 3.0f * k * t - 40.0f}, RotationOrder::kXYZ);
    }
    m.frame_translations(f)[0] = {0.05f * t, 0.9f, -0.02f * t};
  }
  return m;
}

TEST(BvhWriter, RoundTripKeepsPositionsOrdersAndEndSites) {
  const Motion m = sample_motion();
  std::ostringstream out;
  write_bvh(out, m);
  auto back = parse_bvh(out.str(), "roundtrip.bvh");
  ASSERT_TRUE(back) << back.error().to_string();
  ASSERT_EQ(back->frame_count, m.frame_count);
  EXPECT_EQ(back->skeleton.names, m.skeleton.names);
  EXPECT_EQ(back->skeleton.rotation_orders, m.skeleton.rotation_orders);
  EXPECT_EQ(back->skeleton.end_sites.size(), 2u);
  EXPECT_NEAR(back->frame_time, m.frame_time, 1e-12);
  std::vector<Transform> a(4), b(4);
  for (int f = 0; f < m.frame_count; ++f) {
    forward_kinematics(m, f, a);
    forward_kinematics(*back, f, b);
    for (int j = 0; j < 4; ++j) EXPECT_LT(length(a[j].translation - b[j].translation), 1e-6f);
  }
}

TEST(BvhWriter, UnitScaleWritesCentimetres) {
  const Motion m = sample_motion();
  std::ostringstream out;
  write_bvh(out, m, {.unit_scale = 100.0});
  auto back = parse_bvh(out.str(), "cm.bvh");
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->root_translation(10).x, 100.0f * m.root_translation(10).x, 1e-4f);
}

TEST(BvhWriter, SaveIsAtomicAndLeavesNoPartialFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "fatgraph_writer_test";
  fs::create_directories(dir);
  const std::string path = (dir / "out.bvh").string();
  ASSERT_TRUE(save_bvh(path, sample_motion()));
  EXPECT_TRUE(read_bvh(path));
  // A folder that does not exist: an error, and nothing is created.
  const std::string bad = (dir / "missing" / "out.bvh").string();
  auto s = save_bvh(bad, sample_motion());
  EXPECT_FALSE(s);
  EXPECT_FALSE(fs::exists(bad));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fg
