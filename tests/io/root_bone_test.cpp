// Root-bone rigs: a take whose path and heading sit on a bone above the
// hips reads as the same body as the take without it (find_body_root), a
// corpus mixing the two builds as the corpus without it, and the written
// root bone (with_root_bone, synth --root-bone) stands on the floor, turns
// only about +Y and leaves every joint where it was.
#include "fatgraph/io/root_bone.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "fatgraph/core/body_root.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/io/character_mapping.h"
#include "fatgraph/io/import.h"
#include "root_bone_take.h"
#include "test_paths.h"
#include "test_positions.h"

namespace fg {
namespace {

namespace fs = std::filesystem;

std::vector<Vec3> positions(const Motion& m, int f) { return test::frame_positions(m, f); }

// A take on a root bone reads as the same body: the hips below it.
TEST(RootBone, TheBodyOfATakeOnARootBoneIsTheHipsBelowIt) {
  FG_REQUIRE_MOCAP();
  auto original = read_bvh(test::mocap_dir() + "/walk/cmu16_snu_retarget/16_24_1.bvh");
  ASSERT_TRUE(original) << original.error().to_string();
  EXPECT_EQ(find_body_root(*original), 0);
  const Motion rooted = test::on_a_root_bone(*original);
  EXPECT_EQ(find_body_root(rooted), 1);
  const Motion body = from_body_root(rooted, 1);
  double worst = 0.0;
  for (int f = 0; f < original->frame_count; f += 7) {
    const std::vector<Vec3> a = positions(*original, f), b = positions(body, f);
    for (std::size_t j = 0; j < a.size(); ++j) worst = std::max(worst, double(length(a[j] - b[j])));
  }
  EXPECT_LT(worst, 1e-3);  // centimetres: the file's unit
  // Its character skeleton is the one of the take without the bone.
  const Skeleton a = character_skeleton(*original), b = character_skeleton(rooted);
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.parents, b.parents);
}

TEST(RootBone, AWrittenRootBoneStandsOnTheFloorAndMovesNoJoint) {
  FG_REQUIRE_MOCAP();
  ImportOptions o;
  o.fps = 30.0;
  auto imported = import_motion(test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh", o);
  ASSERT_TRUE(imported) << imported.error().to_string();
  const Motion& m = imported->motion;
  const std::vector<float> heading = test::hips_headings(m);
  auto rooted = with_root_bone(m, "root", heading, "test");
  ASSERT_TRUE(rooted) << rooted.error().to_string();
  ASSERT_EQ(rooted->joint_count(), m.joint_count() + 1);
  EXPECT_EQ(rooted->skeleton.names[0], "root");
  EXPECT_EQ(rooted->skeleton.names[1], m.skeleton.names[0]);
  // Written and read back as a BVH file.
  const fs::path dir = fs::temp_directory_path() / ("fg_root_out_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "rooted.bvh").string();
  ASSERT_TRUE(save_bvh(file, *rooted));
  auto back = read_bvh(file);
  fs::remove_all(dir);
  ASSERT_TRUE(back) << back.error().to_string();
  double worst = 0.0, height = 0.0, tilt = 0.0, yaw_error = 0.0;
  for (int f = 0; f < m.frame_count; ++f) {
    const std::vector<Vec3> a = positions(m, f), b = positions(*back, f);
    for (std::size_t j = 0; j < a.size(); ++j)
      worst = std::max(worst, double(length(a[j] - b[j + 1])));
    height = std::max(height, double(std::fabs(b[0].y)));
    const Quat q = back->frame_rotations(f)[0];
    tilt = std::max(tilt, double(std::hypot(q.x, q.z)));  // only about +Y
    const Vec3 z = rotate(q, Vec3{0.0f, 0.0f, 1.0f});
    yaw_error = std::max(
        yaw_error, std::fabs(std::remainder(double(std::atan2(z.x, z.z)) - heading[std::size_t(f)],
                                            2.0 * 3.14159265358979)));
  }
  EXPECT_LT(worst, 1e-4);  // metres
  EXPECT_LT(height, 1e-6);
  EXPECT_LT(tilt, 1e-5);
  EXPECT_LT(yaw_error, 1e-4);
  // Read again, the root bone is above the body: the hips are its root.
  EXPECT_EQ(find_body_root(*back), 1);

  EXPECT_FALSE(with_root_bone(m, "", heading, "t"));
  EXPECT_FALSE(with_root_bone(m, "Hips", heading, "t"));  // already a joint
  EXPECT_FALSE(with_root_bone(m, "my root", heading, "t"));
  EXPECT_FALSE(with_root_bone(m, "root", std::vector<float>(3, 0.0f), "t"));
  std::vector<float> bad = heading;
  bad[5] = std::nanf("");
  auto r = with_root_bone(m, "root", bad, "t");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field, "headings");
}

}  // namespace
}  // namespace fg
