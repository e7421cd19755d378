// A static root above the hips changes nothing downstream: the same clip
// with and without it gives the same distance matrix, hubs, edges and fat
// edges. (Before the body root was found, the fixed point entered the pose
// metric: poses one gait cycle apart measured ~0.19 instead of ~0.02.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "distance_reference.h"
#include "fatgraph/io/import.h"
#include "fatgraph/offline/distance_matrix.h"
#include "fatgraph/offline/graph_builder.h"
#include "static_root_bvh.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

struct Built {
  PoseFeatures features;
  std::vector<float> distances;
  FatGraph graph;
};

Built build(const Motion& m) {
  const Motion* clips[] = {&m};
  auto f = PoseFeatures::build(clips);
  EXPECT_TRUE(f) << f.error().to_string();
  Built b{std::move(f).value(), {}, {}};
  auto d = distance_matrix(b.features);
  EXPECT_TRUE(d) << d.error().to_string();
  if (d) b.distances = std::move(d).value();
  auto g = build_fat_graph(b.features, {});
  EXPECT_TRUE(g) << g.error().to_string();
  if (g) b.graph = std::move(g).value();
  return b;
}

// `exact`: the root's values are all zero, so the body's world positions
// are bit for bit those of the original and so are the engine's distances.
// Otherwise a 30° turn in float moves each position by rounding (~1e-7 m),
// which the reference distance (double, pair by pair) passes on as such but
// the engine's float cancellation near D = 0 amplifies up to ~1e-5 (its
// documented accuracy against the reference is 1e-4).
void expect_same_graph(const std::string& relative, const std::string& root_values, bool exact) {
  const std::string path = test::mocap_dir() + "/" + relative;
  const ImportOptions io = test::import_at_fps(30.0);
  auto original = import_motion(path, io);
  ASSERT_TRUE(original) << original.error().to_string();
  auto wrapped = test::import_with_static_root(path, root_values, io);
  ASSERT_TRUE(wrapped) << wrapped.error().to_string();
  const Built a = build(original->motion);
  const Built b = build(wrapped->motion);

  // The static root gets weight 0; every other joint keeps its weight.
  ASSERT_EQ(b.features.joint_weights().size(), a.features.joint_weights().size() + 1);
  EXPECT_EQ(b.features.joint_weights()[0], 0.0);
  for (std::size_t j = 0; j < a.features.joint_weights().size(); ++j)
    EXPECT_EQ(b.features.joint_weights()[j + 1], a.features.joint_weights()[j]) << j;
  EXPECT_NEAR(b.features.height(), a.features.height(), 1e-6);

  ASSERT_EQ(b.distances.size(), a.distances.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < a.distances.size(); ++k)
    worst = std::max(worst, std::fabs(double(b.distances[k]) - a.distances[k]));
  EXPECT_LE(worst, exact ? 1e-6 : 5e-5);
  // Every tenth row against every column, by the reference.
  double worst_reference = 0.0;
  for (int i = 0; i < a.features.frame_count(); i += 10)
    for (int j = 0; j < a.features.frame_count(); ++j)
      worst_reference = std::max(worst_reference, std::fabs(reference_distance(b.features, i, j) -
                                                            reference_distance(a.features, i, j)));
  EXPECT_LE(worst_reference, 1e-6);
  // The test can tell: weighting the static root as a body joint (what the
  // defaults did before) changes the matrix far beyond that.
  PoseFeatureOptions counted;
  counted.joint_weights = b.features.joint_weights();
  counted.joint_weights[0] = 1.0;
  const Motion* clips[] = {&wrapped->motion};
  auto with_root = PoseFeatures::build(clips, counted);
  ASSERT_TRUE(with_root) << with_root.error().to_string();
  auto d_root = distance_matrix(*with_root);
  ASSERT_TRUE(d_root) << d_root.error().to_string();
  double moved = 0.0;
  for (std::size_t k = 0; k < a.distances.size(); ++k)
    moved = std::max(moved, std::fabs(double((*d_root)[k]) - a.distances[k]));
  EXPECT_GT(moved, 0.01);

  const FatGraph& ga = a.graph;
  const FatGraph& gb = b.graph;
  ASSERT_EQ(gb.hubs.size(), ga.hubs.size());
  for (std::size_t h = 0; h < ga.hubs.size(); ++h) {
    EXPECT_EQ(gb.hubs[h].base, ga.hubs[h].base) << "hub " << h;
    EXPECT_EQ(gb.hubs[h].matches, ga.hubs[h].matches) << "hub " << h;
  }
  ASSERT_EQ(gb.edges.size(), ga.edges.size());
  for (std::size_t e = 0; e < ga.edges.size(); ++e) {
    const Edge& x = ga.edges[e];
    const Edge& y = gb.edges[e];
    EXPECT_TRUE(x.clip == y.clip && x.first == y.first && x.end == y.end && x.from == y.from &&
                x.to == y.to)
        << "edge " << e;
  }
  ASSERT_EQ(gb.fat_edges.size(), ga.fat_edges.size());
  for (std::size_t e = 0; e < ga.fat_edges.size(); ++e) {
    EXPECT_EQ(gb.fat_edges[e].from, ga.fat_edges[e].from) << "fat edge " << e;
    EXPECT_EQ(gb.fat_edges[e].to, ga.fat_edges[e].to) << "fat edge " << e;
    EXPECT_EQ(gb.fat_edges[e].members, ga.fat_edges[e].members) << "fat edge " << e;
  }
  std::printf(
      "%s + static root (%s): %d frames, max |D - D0| = %.3g over the whole matrix "
      "(%.3g with the root weighted), %.3g by the reference on every 10th row; "
      "%zu hubs, %zu edges, %zu fat edges (original: %zu, %zu, %zu)\n",
      relative.c_str(), root_values.c_str(), a.features.frame_count(), worst, moved,
      worst_reference, gb.hubs.size(), gb.edges.size(), gb.fat_edges.size(), ga.hubs.size(),
      ga.edges.size(), ga.fat_edges.size());
}

TEST(StaticRoot, CmuWalkGivesTheSameMatrixAndGraph) {
  FG_REQUIRE_MOCAP();
  expect_same_graph("walk/cmu_cgspeed/144_03.bvh", "0 0 0 0 0 0", true);
  // Z X Y rotation order: a 30° yaw, and a shift in every direction.
  expect_same_graph("walk/cmu_cgspeed/144_03.bvh", "10 -3 25 0 0 30", false);
}

TEST(StaticRoot, SnuWalkGivesTheSameMatrixAndGraph) {
  FG_REQUIRE_MOCAP();
  expect_same_graph("walk/cmu69_snu_retarget/69_06_1.bvh", "0 0 0 0 0 0", true);
  expect_same_graph("walk/cmu69_snu_retarget/69_06_1.bvh", "120 -40 -250 0 0 30", false);
}

}  // namespace
}  // namespace fg
