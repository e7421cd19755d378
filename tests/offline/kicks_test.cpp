// Kicks in sparring (issue 8 part 3): the feet and leg chains found by name,
// the per-fat-edge statistics the report prints, and the kicks profile that
// groups the SNU sparring kicks where the general settings do not.
#include <gtest/gtest.h>

#include <cstdio>

#include "fatgraph/core/body_root.h"
#include "fatgraph/io/import.h"
#include "fatgraph/offline/build_profile.h"
#include "fatgraph/offline/fat_edge_stats.h"
#include "fatgraph/offline/feet.h"
#include "fatgraph/offline/graph_builder.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

std::vector<Motion> load_folder(const std::string& folder) {
  std::vector<Motion> clips;
  for (const auto& path : test::files_with_extension(test::mocap_dir() + "/" + folder, ".bvh")) {
    auto m = import_motion(path, test::import_at_fps(30.0));
    EXPECT_TRUE(m) << m.error().to_string();
    if (m) clips.push_back(std::move(m->motion));
  }
  return clips;
}

std::vector<const Motion*> pointers(const std::vector<Motion>& clips) {
  std::vector<const Motion*> p;
  for (const Motion& m : clips) p.push_back(&m);
  return p;
}

struct Built {
  FatGraph graph;
  std::vector<FatEdgeStats> stats;
};

Built build(const std::vector<Motion>& clips, BuildProfile profile) {
  const BuildProfileSettings s = build_profile_settings(profile);
  PoseFeatureOptions fo;
  if (s.legs_only)
    fo.joint_weights = leg_chain_weights(clips[0].skeleton, find_body_root(clips[0]));
  auto features = PoseFeatures::build(pointers(clips), fo);
  EXPECT_TRUE(features) << features.error().to_string();
  GraphBuildOptions go;
  go.pose_threshold = s.pose_threshold;
  go.edge_threshold = s.edge_threshold;
  auto g = build_fat_graph(*features, go);
  EXPECT_TRUE(g) << g.error().to_string();
  auto stats = fat_edge_stats(pointers(clips), *g, features->height());
  EXPECT_TRUE(stats) << stats.error().to_string();
  return {std::move(*g), std::move(*stats)};
}

// Fat edges of at least 3 segments that hold at least 3 kicks, all of one
// foot; printed for the record.
int one_foot_kick_edges(const Built& b, const char* label) {
  int count = 0;
  for (std::size_t k = 0; k < b.stats.size(); ++k) {
    const FatEdgeStats& s = b.stats[k];
    if (s.segments >= 3 && s.kicks_left + s.kicks_right >= 3 &&
        (s.kicks_left == 0 || s.kicks_right == 0)) {
      ++count;
      std::printf(
          "%s: fat edge %zu, %d segments, kicks %d left %d right, %.2f-%.2f s, fastest %s "
          "%.2f m/s, peak %.0f%% of height\n",
          label, k, s.segments, s.kicks_left, s.kicks_right, s.seconds_min, s.seconds_max,
          s.fastest_effector.c_str(), s.peak_speed, 100.0 * s.peak_height);
    }
  }
  std::printf("%s: %zu hubs, %zu fat edges, %d one-foot kick fat edges\n", label,
              b.graph.hubs.size(), b.graph.fat_edges.size(), count);
  return count;
}

TEST(Feet, FoundByNameOnBothSidesAndLegChainsReachTheBodyRoot) {
  FG_REQUIRE_MOCAP();
  auto snu = import_motion(test::mocap_dir() + "/kicks/snu_martial_arts/s_001_3_1.bvh",
                           test::import_at_fps(30.0));
  ASSERT_TRUE(snu) << snu.error().to_string();
  const Skeleton& sk = snu->motion.skeleton;
  const FeetEndSites feet = find_feet(sk);
  ASSERT_EQ(feet.left.size(), 1u);
  ASSERT_EQ(feet.right.size(), 1u);
  EXPECT_EQ(sk.names[static_cast<std::size_t>(
                sk.end_sites[static_cast<std::size_t>(feet.left[0])].joint)],
            "LeftToe");
  const std::vector<double> w = leg_chain_weights(sk, find_body_root(snu->motion));
  ASSERT_EQ(w.size(), static_cast<std::size_t>(sk.joint_count()));
  std::vector<std::string> weighted;
  for (int j = 0; j < sk.joint_count(); ++j)
    if (w[static_cast<std::size_t>(j)] > 0.0)
      weighted.push_back(sk.names[static_cast<std::size_t>(j)]);
  const std::vector<std::string> expected{"Hips",     "LeftUpLeg", "LeftLeg",
                                          "LeftFoot", "LeftToe",   "RightUpLeg",
                                          "RightLeg", "RightFoot", "RightToe"};
  EXPECT_EQ(weighted, expected);

  // A skeleton without named feet gives no legs-only weights.
  Skeleton bare;
  bare.add_joint("a", -1, {});
  bare.add_joint("b", 0, {0, 1, 0});
  bare.end_sites.push_back({1, {0, 1, 0}});
  EXPECT_TRUE(leg_chain_weights(bare, 0).empty());
}

TEST(FatEdgeStats, WalkingHoldsNoKicksAndCmuFrontKicksAreRightFooted) {
  FG_REQUIRE_MOCAP();
  auto walk =
      import_motion(test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh", test::import_at_fps(30.0));
  ASSERT_TRUE(walk) << walk.error().to_string();
  std::vector<Motion> w;
  w.push_back(std::move(walk->motion));
  const Built bw = build(w, BuildProfile::kGeneral);
  ASSERT_FALSE(bw.stats.empty());
  EXPECT_EQ(bw.stats[0].kicks_left + bw.stats[0].kicks_right, 0);
  EXPECT_GT(bw.stats[0].peak_speed, 1.0);  // a walking foot or hand, in m/s
  EXPECT_LT(bw.stats[0].peak_speed, 10.0);
  EXPECT_EQ(bw.stats[0].segments, static_cast<int>(bw.graph.fat_edges[0].members.size()));

  // 144_05: repeated right-leg front kicks from a stance (SOURCES.md).
  const std::vector<Motion> kicks = [] {
    std::vector<Motion> v;
    auto m = import_motion(test::mocap_dir() + "/kicks/cmu_cgspeed/144_05.bvh",
                           test::import_at_fps(30.0));
    EXPECT_TRUE(m);
    if (m) v.push_back(std::move(m->motion));
    return v;
  }();
  ASSERT_FALSE(kicks.empty());
  const Built bk = build(kicks, BuildProfile::kGeneral);
  int right = 0, left = 0;
  for (const FatEdgeStats& s : bk.stats) {
    right += s.kicks_right;
    left += s.kicks_left;
  }
  std::printf("144_05: %d right kicks, %d left kicks in %zu fat edges\n", right, left,
              bk.stats.size());
  EXPECT_GE(right, 8);
  EXPECT_EQ(left, 0);
}

TEST(KicksProfile, GroupsSparringKicksOfOneFootThatTheGeneralSettingsDoNot) {
  FG_REQUIRE_MOCAP();
  const std::vector<Motion> clips = load_folder("kicks/snu_martial_arts");
  ASSERT_EQ(clips.size(), 20u);
  const int general = one_foot_kick_edges(build(clips, BuildProfile::kGeneral), "general");
  const int kicks = one_foot_kick_edges(build(clips, BuildProfile::kKicks), "kicks profile");
  EXPECT_EQ(general, 0);  // the problem the profile solves
  EXPECT_GE(kicks, 3);
}

}  // namespace
}  // namespace fg
