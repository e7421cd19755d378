// One connected graph (issue 8 part 5): the strongly connected parts of a
// hub graph, and the automatic hub search keeping short walking takes in one
// part with one hub.
#include "fatgraph/offline/graph_parts.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "fatgraph/io/import.h"
#include "fatgraph/offline/graph_builder.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

TEST(GraphParts, PartsAreStronglyConnectedAndSortedByShare) {
  // Hubs 0 <-> 1 form a part; hub 2 loops on itself; hub 3 is reached from
  // 2 and never left (on no cycle: no part).
  FatGraph g;
  g.hubs.resize(4);
  g.edges = {{0, 0, 31, 0, 1},
             {0, 30, 71, 1, 0},
             {0, 70, 101, 0, 0},
             {1, 100, 111, 2, 2},
             {1, 110, 131, 2, 3}};
  g.fat_edges = {
      {0, 1, {0}, ""}, {1, 0, {1}, ""}, {0, 0, {2}, ""}, {2, 2, {3}, ""}, {2, 3, {4}, ""}};
  const std::vector<GraphPart> parts = strongly_connected_parts(g, 200);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0].hubs, (std::vector<int>{0, 1}));
  EXPECT_EQ(parts[0].fat_edges, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(parts[0].segments, 3);
  EXPECT_EQ(parts[0].frames, 100);
  EXPECT_DOUBLE_EQ(parts[0].share, 0.5);
  EXPECT_EQ(parts[1].hubs, (std::vector<int>{2}));
  EXPECT_EQ(parts[1].fat_edges, (std::vector<int>{3}));
  EXPECT_DOUBLE_EQ(parts[1].share, 10.0 / 200.0);

  const std::vector<int> comp = strongly_connected_components(4, {{0, 1}, {1, 0}, {2, 2}, {2, 3}});
  EXPECT_EQ(comp[0], comp[1]);
  EXPECT_NE(comp[2], comp[3]);
  EXPECT_NE(comp[0], comp[2]);
}

// Three short takes give one hub whose fat edge holds at least 80% of the
// segments, in one strongly connected part. Before the search checked the
// parts, 69_24-26 gave a second hub at the takes' starts that the walk
// could never reach.
void expect_one_hub(const std::string& folder, const std::vector<std::string>& names) {
  std::vector<Motion> clips;
  for (const std::string& n : names) {
    auto m = import_motion(test::mocap_dir() + "/" + folder + "/" + n + ".bvh",
                           test::import_at_fps(30.0));
    ASSERT_TRUE(m) << m.error().to_string();
    clips.push_back(std::move(m->motion));
  }
  std::vector<const Motion*> p;
  for (const Motion& m : clips) p.push_back(&m);
  auto f = PoseFeatures::build(p);
  ASSERT_TRUE(f) << f.error().to_string();
  auto g = build_fat_graph(*f, {});
  ASSERT_TRUE(g) << g.error().to_string();
  const std::vector<GraphPart> parts = strongly_connected_parts(*g, f->frame_count());
  std::size_t biggest = 0;
  for (const FatEdge& fe : g->fat_edges) biggest = std::max(biggest, fe.members.size());
  std::printf(
      "%s %s..: %d frames, %zu hubs, %zu segments, biggest fat edge %zu, %zu parts, "
      "main part %.0f%% of the motion\n",
      folder.c_str(), names[0].c_str(), f->frame_count(), g->hubs.size(), g->edges.size(), biggest,
      parts.size(), parts.empty() ? 0.0 : 100.0 * parts[0].share);
  EXPECT_EQ(g->hubs.size(), 1u);
  EXPECT_EQ(parts.size(), 1u);
  EXPECT_GE(static_cast<double>(biggest), 0.8 * static_cast<double>(g->edges.size()));
}

TEST(GraphParts, ThreeShortWalkingTakesGiveOneHubInOnePart) {
  FG_REQUIRE_MOCAP();
  expect_one_hub("walk/cmu69_snu_retarget", {"69_24_1", "69_25_1", "69_26_1"});
  expect_one_hub("walk/cmu69_snu_retarget", {"69_24_1", "69_29_1", "69_32_1"});
  expect_one_hub("walk/cmu16_snu_retarget", {"16_21_1", "16_24_1", "16_26_1"});  // 2.6 s each
}

}  // namespace
}  // namespace fg
