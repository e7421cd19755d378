// Fat-graph authoring on data whose answer is known: the synthetic walk
// (ground truth from the generator) and real walking capture.
#include "fatgraph/offline/graph_builder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>

#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/import.h"
#include "fatgraph/offline/dtw.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

struct Corpus {
  std::vector<Motion> clips;
  PoseFeatures features;
};

Corpus make_corpus(std::vector<Motion> clips, PoseFeatureOptions options = {}) {
  std::vector<const Motion*> p;
  for (const Motion& m : clips) p.push_back(&m);
  auto f = PoseFeatures::build(p, options);
  EXPECT_TRUE(f) << f.error().to_string();
  return {std::move(clips), std::move(f).value()};
}

TEST(GraphBuilder, SyntheticWalkGivesOneHubAndOneFatEdgeOfAllCycles) {
  std::vector<Motion> clips;
  std::vector<SyntheticWalk> truth;
  for (int seed = 11; seed < 15; ++seed) {
    SyntheticWalkOptions o;
    o.steps = 20;
    o.seed = static_cast<std::uint64_t>(seed);
    auto w = generate_synthetic_walk(o);
    ASSERT_TRUE(w) << w.error().to_string();
    clips.push_back(w->motion);
    truth.push_back(std::move(w).value());
  }
  Corpus c = make_corpus(std::move(clips));
  auto g = build_fat_graph(c.features, {});
  ASSERT_TRUE(g) << g.error().to_string();
  ASSERT_EQ(g->hubs.size(), 1u);
  ASSERT_EQ(g->fat_edges.size(), 1u);
  const FatEdge& walk = g->fat_edges[0];
  EXPECT_EQ(walk.from, 0);
  EXPECT_EQ(walk.to, 0);
  EXPECT_EQ(walk.members.size(), g->edges.size());
  // A hub at any phase bounds every full cycle of each clip, and at one
  // phase (the clip's first frame) one more.
  int full_cycles = 0;
  for (const SyntheticWalk& w : truth) full_cycles += w.full_cycles;
  EXPECT_GE(static_cast<int>(walk.members.size()), full_cycles);
  EXPECT_LE(static_cast<int>(walk.members.size()), full_cycles + 4);
  // Every segment is exactly one gait cycle: it holds one left heel strike.
  for (int e : walk.members) {
    const Edge& edge = g->edges[static_cast<std::size_t>(e)];
    const SyntheticWalk& w = truth[static_cast<std::size_t>(edge.clip)];
    const int offset = c.features.clip_first(edge.clip);
    int strikes = 0;
    for (int s : w.left_heel_strikes)
      strikes += (s + offset >= edge.first && s + offset < edge.end - 1) ? 1 : 0;
    EXPECT_EQ(strikes, 1) << "edge " << e << " [" << edge.first << ", " << edge.end << ")";
  }
}

TEST(GraphBuilder, NanThresholdsAndHugeGapsAreRefused) {
  SyntheticWalkOptions o;
  o.steps = 8;
  auto w = generate_synthetic_walk(o);
  ASSERT_TRUE(w);
  Corpus c = make_corpus({w->motion});
  // NaN is not "0 = the default"; a gap of 8e7 s would overflow lround.
  // Each refusal is an option error that names its field, so a tool can
  // name its own flag for it.
  auto refused = [&](const std::function<void(GraphBuildOptions&)>& set, const std::string& field) {
    GraphBuildOptions bad;
    set(bad);
    auto g = build_fat_graph(c.features, bad);
    ASSERT_FALSE(g) << field;
    EXPECT_EQ(g.error().code, ErrorCode::kInvalidArgument) << g.error().message;
    EXPECT_EQ(g.error().field, field) << g.error().message;
  };
  refused([](GraphBuildOptions& g) { g.pose_threshold = std::nan(""); }, "pose_threshold");
  refused([](GraphBuildOptions& g) { g.edge_threshold = std::nan(""); }, "edge_threshold");
  refused([](GraphBuildOptions& g) { g.edge_threshold = -0.5; }, "edge_threshold");
  refused([](GraphBuildOptions& g) { g.hubs = -1; }, "hubs");
  refused([](GraphBuildOptions& g) { g.min_matches = -2; }, "min_matches");
  refused([](GraphBuildOptions& g) { g.min_matches = 1; }, "min_matches");
  // 0 is no longer "the default": a threshold of 0 is refused.
  refused([](GraphBuildOptions& g) { g.pose_threshold = 0.0; }, "pose_threshold");
  refused([](GraphBuildOptions& g) { g.edge_threshold = 0.0; }, "edge_threshold");
  const int frames = c.features.frame_count();
  refused([&](GraphBuildOptions& g) { g.base_frames = {frames}; }, "base_frames");
  for (const double gap : {8e7, -1.0, std::nan("")}) {
    GraphBuildOptions bad;
    bad.min_gap_s = gap;
    auto g = build_fat_graph(c.features, bad);
    ASSERT_FALSE(g) << gap;
    EXPECT_NE(g.error().message.find("minimum gap"), std::string::npos) << g.error().message;
    refused([&](GraphBuildOptions& b) { b.min_gap_s = gap; }, "min_gap_s");
  }
}

TEST(GraphBuilder, UserBaseAndHandEditsSurviveARebuild) {
  SyntheticWalkOptions o;
  o.steps = 16;
  auto w = generate_synthetic_walk(o);
  ASSERT_TRUE(w);
  Corpus c = make_corpus({w->motion});
  GraphBuildOptions options;
  options.base_frames = {40};
  auto g = build_fat_graph(c.features, options);
  ASSERT_TRUE(g) << g.error().to_string();
  ASSERT_GE(g->hubs.size(), 1u);
  EXPECT_EQ(g->hubs[0].base, 40);
  EXPECT_TRUE(g->hubs[0].user_base);
  ASSERT_GE(g->hubs[0].matches.size(), 4u);
  // Remove one match by hand; a rebuild with the same base keeps it removed.
  const int removed = g->hubs[0].matches[2];
  g->hubs[0].removed.push_back(removed);
  std::erase(g->hubs[0].matches, removed);
  g->fat_edges[0].name = "walk";
  auto again = build_fat_graph(c.features, options, &*g);
  ASSERT_TRUE(again);
  EXPECT_EQ(std::count(again->hubs[0].matches.begin(), again->hubs[0].matches.end(), removed), 0);
  EXPECT_EQ(again->fat_edges[0].name, "walk");
  // Moving an edge into a group of its own is kept too.
  const Edge moved = again->edges[0];
  again->assignments.push_back({moved.clip, moved.first, moved.end, true, 0, 0, 0});
  ASSERT_TRUE(rebuild_edges(c.features, *again, again->edge_threshold));
  const int fe = fat_edge_of(*again, 0);
  ASSERT_GE(fe, 0);
  EXPECT_EQ(again->fat_edges[static_cast<std::size_t>(fe)].members.size(), 1u);
}

TEST(GraphBuilder, MatchSetIsLocalMinimaAtLeastAGapApart) {
  SyntheticWalkOptions o;
  o.steps = 12;
  auto w = generate_synthetic_walk(o);
  ASSERT_TRUE(w);
  Corpus c = make_corpus({w->motion});
  auto m = find_match_set(c.features, 50, 0.06, 9);
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_TRUE(std::binary_search(m->begin(), m->end(), 50));
  for (std::size_t i = 1; i < m->size(); ++i) EXPECT_GE((*m)[i] - (*m)[i - 1], 9);
  EXPECT_GE(m->size(), 4u);  // one per cycle
  EXPECT_FALSE(find_match_set(c.features, -1, 0.06, 9));
  EXPECT_FALSE(find_match_set(c.features, 0, 0.0, 9));
}

// Left steps counted independently of the graph: stance phases of the left
// foot (horizontal speed under 0.25 m/s after being above 0.6 m/s).
int count_left_steps(const Motion& m) {
  int foot = -1;
  for (int j = 0; j < m.joint_count() && foot < 0; ++j) {
    std::string n = m.skeleton.names[static_cast<std::size_t>(j)];
    for (char& ch : n) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (n.find("left") != std::string::npos && (n.find("foot") != std::string::npos)) foot = j;
  }
  if (foot < 0) return 0;
  std::vector<Transform> g(static_cast<std::size_t>(m.joint_count()));
  int steps = 0;
  bool swinging = false;
  Vec3 last{};
  for (int f = 0; f < m.frame_count; ++f) {
    forward_kinematics(m, f, g);
    const Vec3 p = g[static_cast<std::size_t>(foot)].translation;
    if (f > 0) {
      const double speed = std::hypot(p.x - last.x, p.z - last.z) / m.frame_time;
      if (speed > 0.6) swinging = true;
      if (swinging && speed < 0.25) {
        ++steps;
        swinging = false;
      }
    }
    last = p;
  }
  return steps;
}

TEST(GraphBuilder, RealFigureEightWalkIsOneHubOneFatEdge) {
  FG_REQUIRE_MOCAP();
  const ImportOptions io = test::import_at_fps(30.0);
  auto m = import_motion(test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh", io);
  ASSERT_TRUE(m) << m.error().to_string();
  const int cycles = count_left_steps(m->motion);
  Corpus c = make_corpus({m->motion});
  auto g = build_fat_graph(c.features, {});
  ASSERT_TRUE(g) << g.error().to_string();
  EXPECT_EQ(g->hubs.size(), 1u);
  ASSERT_GE(g->fat_edges.size(), 1u);
  const std::size_t biggest = g->fat_edges[0].members.size();
  std::printf("144_03: %d left steps counted, %zu hubs, %zu fat edges, biggest %zu segments\n",
              cycles, g->hubs.size(), g->fat_edges.size(), biggest);
  EXPECT_GE(static_cast<double>(biggest), 0.8 * cycles);
}

// CMU 69 walks and turns: one hub, and one main fat edge of single gait
// cycles. Before the group bound (kMaxFatEdgeLengthRatio, issue 17) single
// linkage chained 304 segments of 10 to 104 frames into one fat edge; now
// the main one holds the single cycles of every tempo within 1.75x, and the
// segments that span two or more cycles (the hub missed while turning) or a
// half cycle form fat edges of their own. Built as `fatgraph build` builds
// it, with the hub's matches' feet on the floor as the base's
// (GraphBuildOptions::match_contacts): the hub sits at a left toe-off, and
// without the rule it matched frames whose left foot still stood, whose
// segments made 6 more fat edges (the main one held 181 segments, not 248).
TEST(GraphBuilder, RealRetargetedWalksAreOneHubAndOneMainFatEdgeOfSingleCycles) {
  FG_REQUIRE_MOCAP();
  const ImportOptions io = test::import_at_fps(30.0);
  std::vector<Motion> clips;
  int cycles = 0;
  for (const auto& path :
       test::files_with_extension(test::mocap_dir() + "/walk/cmu69_snu_retarget", ".bvh")) {
    auto m = import_motion(path, io);
    ASSERT_TRUE(m) << m.error().to_string();
    cycles += count_left_steps(m->motion);
    clips.push_back(std::move(m->motion));
  }
  PoseFeatureOptions with_contacts;
  with_contacts.contacts = true;
  Corpus c = make_corpus(std::move(clips), with_contacts);
  ASSERT_EQ(c.features.contact_legs(), 2);
  GraphBuildOptions o;
  o.match_contacts = true;
  auto g = build_fat_graph(c.features, o);
  ASSERT_TRUE(g) << g.error().to_string();
  EXPECT_EQ(g->hubs.size(), 1u);
  ASSERT_GE(g->fat_edges.size(), 1u);
  const std::size_t biggest = g->fat_edges[0].members.size();
  std::printf(
      "cmu69_snu_retarget: %d left steps counted, %zu hubs, %zu fat edges, biggest %zu segments\n",
      cycles, g->hubs.size(), g->fat_edges.size(), biggest);
  EXPECT_GE(static_cast<double>(biggest), 0.8 * cycles);
  EXPECT_LE(g->fat_edges.size(), 3u);
  // Every match stands on the base's feet.
  const Hub& hub = g->hubs[0];
  for (int m : hub.matches)
    for (int l = 0; l < c.features.contact_legs(); ++l)
      EXPECT_EQ(c.features.planted(m, l), c.features.planted(hub.base, l)) << m;
  int shortest = 1 << 30, longest = 0;
  for (int e : g->fat_edges[0].members) {
    const Edge& edge = g->edges[static_cast<std::size_t>(e)];
    shortest = std::min(shortest, edge.end - edge.first - 1);
    longest = std::max(longest, edge.end - edge.first - 1);
  }
  EXPECT_LE(longest, kMaxFatEdgeLengthRatio * shortest);
  // One cycle at 30 fps lasts about a second: never a half or two cycles.
  EXPECT_GE(shortest, 22);
  EXPECT_LE(longest, 50);
}

}  // namespace
}  // namespace fg

namespace fg {
namespace {

// The grouping's DTW stops early once a pair's distance is proven at or above
// the edge threshold (DtwOptions::abandon_at). On real tennis takes, every
// pair of edges that the grouping may compare gets the same decision from
// the bounded programme as from the full one, and some pairs are abandoned
// (most of those that do not link: the bound does work).
TEST(GraphBuilder, BoundedDtwDecidesEveryTennisPairAsTheFullOne) {
  FG_REQUIRE_MOCAP();
  const ImportOptions io = test::import_at_fps(30.0);
  std::vector<Motion> clips;
  const auto files = test::files_with_extension(test::mocap_dir() + "/batting/snu_tennis", ".bvh");
  ASSERT_GE(files.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    auto m = import_motion(files[k], io);
    ASSERT_TRUE(m) << m.error().to_string();
    clips.push_back(std::move(m->motion));
  }
  Corpus c = make_corpus(std::move(clips));
  auto g = build_fat_graph(c.features, {});
  ASSERT_TRUE(g) << g.error().to_string();
  const double limit = g->edge_threshold * g->edge_threshold;
  DtwOptions full;
  full.want_path = false;
  DtwOptions bounded = full;
  bounded.abandon_at = limit;
  bounded.run.block_rows = 32;
  int pairs = 0, linked = 0, abandoned = 0;
  for (std::size_t a = 0; a < g->edges.size(); ++a)
    for (std::size_t b = a + 1; b < g->edges.size(); ++b) {
      const Edge& ea = g->edges[a];
      const Edge& eb = g->edges[b];
      if (ea.from != eb.from || ea.to != eb.to) continue;
      auto x = dtw(c.features, ea.first, ea.end, eb.first, eb.end, full);
      auto y = dtw(c.features, ea.first, ea.end, eb.first, eb.end, bounded);
      ASSERT_TRUE(x && y);
      ++pairs;
      linked += x->distance < limit ? 1 : 0;
      abandoned += y->abandoned ? 1 : 0;
      ASSERT_EQ(x->distance < limit, y->distance < limit) << "edges " << a << " and " << b;
      if (!y->abandoned) {
        EXPECT_EQ(x->distance, y->distance);
      }
    }
  std::printf("tennis, 3 takes: %d pairs, %d linked, %d abandoned early\n", pairs, linked,
              abandoned);
  EXPECT_GT(pairs, 100);
  EXPECT_GT(linked, 0);
  // Most pairs that do not link stop early.
  EXPECT_GT(abandoned, (pairs - linked) / 2);
}

}  // namespace
}  // namespace fg
