// Retargeting across rest poses (character_mapping.h): rigs whose bones have
// other local axes than the capture's take the same motion, measured by
// where the joints land.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "blender_export.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/io/character_mapping.h"
#include "fatgraph/io/gltf_writer.h"
#include "fatgraph/io/rest_pose.h"
#include "fatgraph/io/import.h"
#include "fatgraph/io/scene_reader.h"
#include "test_paths.h"
#include "test_positions.h"

namespace fg {
namespace {

Motion walk_clip(const std::string& name) {
  auto m = import_motion(test::mocap_dir() + "/walk/cmu16_snu_retarget/" + name);
  EXPECT_TRUE(m) << m.error().to_string();
  return m ? std::move(m->motion) : Motion{};
}

// The largest distance between the two motions' joints (same joint order)
// at every `step`th frame.
double worst_distance(const Motion& a, const Motion& b, int step = 1) {
  double worst = 0.0;
  for (int f = 0; f < std::min(a.frame_count, b.frame_count); f += step) {
    const std::vector<Vec3> pa = test::frame_positions(a, f), pb = test::frame_positions(b, f);
    for (std::size_t j = 0; j < pa.size(); ++j) worst = std::max(worst, double(length(pa[j] - pb[j])));
  }
  return worst;
}

// The clip on a rig of the same bones whose local axes are turned at random:
// every joint's rest rotation is a turn T (in the world), the offsets keep
// their world directions (expressed in the turned parent axes), and each
// frame's rotations are compensated so that every joint lands where it did.
Motion with_turned_axes(const Motion& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), angle(0.3f, 2.5f);
  const Skeleton& s = m.skeleton;
  const int n = s.joint_count();
  std::vector<Quat> turn(static_cast<std::size_t>(n));
  for (Quat& t : turn) t = quat_from_axis_angle(normalize(Vec3{unit(rng), unit(rng), unit(rng)}), angle(rng));
  Motion out = m;
  Skeleton& r = out.skeleton;
  r.rest_rotations.assign(static_cast<std::size_t>(n), quat_identity());
  for (int j = 0; j < n; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const int p = s.parents[u];
    r.rest_rotations[u] = p < 0 ? turn[0] : normalize(conjugate(turn[static_cast<std::size_t>(p)]) * turn[u]);
    if (p >= 0) r.offsets[u] = rotate(conjugate(turn[static_cast<std::size_t>(p)]), s.offsets[u]);
  }
  for (EndSite& e : r.end_sites) e.offset = rotate(conjugate(turn[static_cast<std::size_t>(e.joint)]), e.offset);
  for (int f = 0; f < m.frame_count; ++f)
    for (int j = 0; j < n; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const int p = s.parents[u];
      const Quat q = m.frame_rotations(f)[u];
      out.frame_rotations(f)[u] =
          p < 0 ? normalize(q * turn[0])
                : normalize(conjugate(turn[static_cast<std::size_t>(p)]) * q * turn[u]);
      if (p >= 0)
        out.frame_translations(f)[u] =
            rotate(conjugate(turn[static_cast<std::size_t>(p)]), m.frame_translations(f)[u]);
    }
  return out;
}

TEST(Retarget, ARigWithTurnedRestAxesGoesBackToTheCaptureWithinATenThousandthOfTheHeight) {
  FG_REQUIRE_MOCAP();
  auto imported = import_motion(test::mocap_dir() + "/walk/cmu16_snu_retarget/16_28_1.bvh");
  ASSERT_TRUE(imported) << imported.error().to_string();
  const Motion& original = imported->motion;
  const double height = imported->height_m;
  const Motion turned = with_turned_axes(original, 7);
  ASSERT_TRUE(validate_skeleton(turned.skeleton));
  // The turned rig is the same body in every frame (our construction is right).
  ASSERT_LE(worst_distance(turned, original), 1e-5 * height);

  // Turned rig -> capture skeleton, and capture -> turned rig.
  auto back = map_onto_character(turned, original.skeleton);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_NEAR(back->report.root_scale, 1.0, 1e-5);
  const double back_error = worst_distance(back->motion, original);
  EXPECT_LE(back_error, 1e-4 * height) << back_error << " m";
  auto there = map_onto_character(original, turned.skeleton);
  ASSERT_TRUE(there) << there.error().to_string();
  const double there_error = worst_distance(there->motion, original);
  EXPECT_LE(there_error, 1e-4 * height) << there_error << " m";
  ::testing::Test::RecordProperty("turned_rest_error_over_height", std::to_string(back_error / height));

  // Copying local rotations by name, as mapping did before rest poses,
  // puts the body elsewhere entirely: the test can tell.
  Motion naive = turned;
  naive.skeleton.rest_rotations.clear();
  auto copied = map_onto_character(naive, original.skeleton);
  ASSERT_TRUE(copied);
  EXPECT_GT(worst_distance(copied->motion, original, 10), 0.2 * height);
}

TEST(Retarget, ARigWrittenAsBvhHasItsRestPoseAsTheZeroPose) {
  FG_REQUIRE_MOCAP();
  auto imported = import_motion(test::mocap_dir() + "/walk/cmu16_snu_retarget/16_28_1.bvh");
  ASSERT_TRUE(imported) << imported.error().to_string();
  const Motion& original = imported->motion;
  const Motion turned = with_turned_axes(original, 11);
  const Motion rezeroed = with_rest_as_zero_pose(turned);
  EXPECT_TRUE(rezeroed.skeleton.rest_rotations.empty());
  EXPECT_LE(worst_distance(rezeroed, original), 1e-5 * imported->height_m);
  // The original's axes were the world's at rest: the rezeroed rig is it.
  for (int f = 0; f < original.frame_count; f += 9)
    for (int j = 0; j < original.joint_count(); ++j)
      EXPECT_LT(angle_between(rezeroed.frame_rotations(f)[static_cast<std::size_t>(j)],
                              original.frame_rotations(f)[static_cast<std::size_t>(j)]),
                1e-4f);
  // save_bvh writes it so, and the file reads back as the same body.
  const std::string path = ::testing::TempDir() + "fg_rezeroed.bvh";
  ASSERT_TRUE(save_bvh(path, turned));
  auto reread = read_bvh(path);
  ASSERT_TRUE(reread) << reread.error().to_string();
  EXPECT_LE(worst_distance(*reread, original), 1e-5 * imported->height_m);
  std::remove(path.c_str());
  // save_gltf too: its nodes rest in the rig's rest pose.
  if (!gltf_writing_supported() || !scene_files_supported()) return;
  const std::string glb = ::testing::TempDir() + "fg_rezeroed.glb";
  ASSERT_TRUE(save_gltf(glb, turned));
  auto read = import_motion(glb);
  ASSERT_TRUE(read) << read.error().to_string();
  EXPECT_TRUE(read->motion.skeleton.rest_rotations.empty());
  auto mapped = map_onto_character(read->motion, original.skeleton);
  ASSERT_TRUE(mapped) << mapped.error().to_string();
  EXPECT_LE(worst_distance(mapped->motion, original), 1e-4 * imported->height_m);
  std::remove(glb.c_str());
}

TEST(Retarget, BvhOntoBvhStillCopiesEveryRotationExactly) {
  FG_REQUIRE_MOCAP();
  const Motion a = walk_clip("16_28_1.bvh"), b = walk_clip("16_24_1.bvh");
  auto mapped = map_onto_character(b, a.skeleton);
  ASSERT_TRUE(mapped) << mapped.error().to_string();
  for (int f = 0; f < b.frame_count; f += 7)
    for (int j = 1; j < a.joint_count(); ++j) {
      const auto i = b.skeleton.find(a.skeleton.names[static_cast<std::size_t>(j)]);
      if (!i) continue;
      const Quat x = mapped->motion.frame_rotations(f)[static_cast<std::size_t>(j)];
      const Quat y = b.frame_rotations(f)[static_cast<std::size_t>(*i)];
      ASSERT_TRUE(x.w == y.w && x.x == y.x && x.y == y.y && x.z == y.z) << a.skeleton.names[j];
    }
}

// Lowest ankle height of each frame.
std::vector<double> ankle_heights(const Motion& m) {
  const std::vector<int> ankles = find_ankles(m.skeleton);
  std::vector<double> out;
  for (int f = 0; f < m.frame_count; ++f) {
    const std::vector<Vec3> p = test::frame_positions(m, f);
    double low = 1e9;
    for (int a : ankles) low = std::min(low, double(p[static_cast<std::size_t>(a)].y));
    out.push_back(low);
  }
  return out;
}

TEST(Retarget, ABlenderGltfRigOfAnotherPerformerKeepsTheFeetOnTheFloor) {
  FG_REQUIRE_MOCAP();
  FG_REQUIRE_BLENDER();
  if (!scene_files_supported()) GTEST_SKIP() << "built without Assimp";
  // The character: Blender's glTF export of CMU subject 124's skeleton (a
  // batting take), with Blender's bone-aligned rest axes; the clip: subject
  // 144's walk, another performer on the same topology, in BVH axes.
  const std::string rig_bvh = test::mocap_dir() + "/batting/cmu_cgspeed/124_07.bvh";
  auto rig_take = import_motion(rig_bvh);
  ASSERT_TRUE(rig_take) << rig_take.error().to_string();
  auto exported = test::blender_export(rig_bvh, rig_take->scale, {"124_07.glb"});
  ASSERT_TRUE(exported) << exported.error().to_string();
  auto rig = import_character_skeleton(exported->front(), {});
  ASSERT_TRUE(rig) << rig.error().to_string();
  ASSERT_FALSE(rig->rest_rotations.empty()) << "Blender's rig has bone-aligned axes";

  auto clip = import_motion(test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh");
  ASSERT_TRUE(clip) << clip.error().to_string();
  auto mapped = map_onto_character(clip->motion, *rig);
  ASSERT_TRUE(mapped) << mapped.error().to_string();
  const double height = rig_take->height_m;
  const std::vector<double> source = ankle_heights(clip->motion);
  const std::vector<double> onto = ankle_heights(mapped->motion);
  ASSERT_EQ(source.size(), onto.size());
  double worst = 0.0;
  for (std::size_t f = 0; f < source.size(); ++f)
    worst = std::max(worst, std::fabs(onto[f] - mapped->report.root_scale * source[f]));
  EXPECT_LE(worst, 0.02 * height) << "ankle height off by " << worst << " m";
  // On the floor: the lowest ankle rests near the rig's own standing ankle height.
  EXPECT_LT(*std::min_element(onto.begin(), onto.end()), 0.1 * height);
  ::testing::Test::RecordProperty("blender_rig_ankle_error_over_height", std::to_string(worst / height));
}

}  // namespace
}  // namespace fg
