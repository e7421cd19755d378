#include "fatgraph/offline/project_edit.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "test_paths.h"

namespace fg {
namespace {

namespace fs = std::filesystem;

// A project built from `files` as `fatgraph build` builds it (default
// settings), with the pose features the edits need.
struct Built {
  Project project;
  PoseFeatures features;
};

Built build_project(const std::vector<std::string>& files) {
  Project p;
  for (const std::string& f : files) p.clips.push_back({f, std::nullopt, std::nullopt, "", 0});
  auto clips = import_project_clips(p);
  EXPECT_TRUE(clips) << clips.error().to_string();
  for (std::size_t c = 0; c < p.clips.size(); ++c) p.clips[c].frames = (*clips)[c].frame_count;
  auto features = build_project_features(p, *clips);
  EXPECT_TRUE(features) << features.error().to_string();
  auto graph = build_fat_graph(*features, graph_build_options(p));
  EXPECT_TRUE(graph) << graph.error().to_string();
  p.graph = std::move(*graph);
  p.pose_threshold = p.graph.pose_threshold;
  p.edge_threshold = p.graph.edge_threshold;
  return {std::move(p), std::move(*features)};
}

class ProjectEditWalk : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fg_project_edit_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    SyntheticWalkOptions o;
    o.steps = 16;
    auto walk = generate_synthetic_walk(o);
    ASSERT_TRUE(walk);
    const std::string clip = (dir_ / "walk.bvh").string();
    ASSERT_TRUE(save_bvh(clip, walk->motion));
    built_ = build_project({clip});
    ASSERT_FALSE(built_.project.graph.hubs.empty());
    ASSERT_TRUE(validate_project(built_.project, "walk"));
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Project& project() { return built_.project; }
  const PoseFeatures& features() const { return built_.features; }

  fs::path dir_;
  Built built_;
};

bool holds(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// A frame halfway between two matches of the hub: never a match itself.
int frame_between_matches(const Hub& hub) {
  EXPECT_GE(hub.matches.size(), 3u);
  return (hub.matches[1] + hub.matches[2]) / 2;
}

bool some_edge_ends_at(const FatGraph& g, int frame) {
  return std::any_of(g.edges.begin(), g.edges.end(),
                     [&](const Edge& e) { return e.first == frame || e.end - 1 == frame; });
}

// The fat edge of two or more members, or -1.
int blendable_fat_edge(const FatGraph& g) {
  for (std::size_t f = 0; f < g.fat_edges.size(); ++f)
    if (g.fat_edges[f].members.size() >= 2) return static_cast<int>(f);
  return -1;
}

int fat_edge_named(const FatGraph& g, const std::string& name) {
  for (std::size_t f = 0; f < g.fat_edges.size(); ++f)
    if (g.fat_edges[f].name == name) return static_cast<int>(f);
  return -1;
}

// Enough of a graph to tell whether an edit changed it.
std::string fingerprint(const FatGraph& g) {
  std::string s;
  for (const Hub& h : g.hubs) {
    s += "h" + std::to_string(h.base) + ":";
    for (int m : h.matches) s += std::to_string(m) + ",";
  }
  for (const Edge& e : g.edges) s += "e" + std::to_string(e.first) + "-" + std::to_string(e.end);
  for (const FatEdge& f : g.fat_edges) {
    s += "f" + f.name + ":";
    for (int m : f.members) s += std::to_string(m) + ",";
  }
  return s + "a" + std::to_string(g.assignments.size());
}

void expect_refused(const Result<EditOutcome>& r, const std::string& says) {
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find(says), std::string::npos) << r.error().message;
}

TEST_F(ProjectEditWalk, AddedMatchJoinsTheHubAndSurvivesRebuilds) {
  const int frame = frame_between_matches(project().graph.hubs[0]);
  ASSERT_FALSE(holds(project().graph.hubs[0].matches, frame));
  auto r = add_match(project(), features(), 0, frame);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_TRUE(holds(project().graph.hubs[0].matches, frame));
  EXPECT_TRUE(holds(project().graph.hubs[0].added, frame));
  EXPECT_TRUE(some_edge_ends_at(project().graph, frame));
  EXPECT_TRUE(validate_project(project(), "walk"));

  ASSERT_TRUE(rebuild(project(), features()));
  EXPECT_TRUE(holds(project().graph.hubs[0].matches, frame));
  // A whole rebuild with the same thresholds finds the hubs again and keeps
  // the hand edit of the hub whose base stayed.
  ASSERT_TRUE(set_thresholds(project(), features(), {}));
  EXPECT_TRUE(holds(project().graph.hubs[0].matches, frame));
  EXPECT_TRUE(some_edge_ends_at(project().graph, frame));

  // Removing it again leaves no trace of the edit.
  ASSERT_TRUE(remove_match(project(), features(), 0, frame));
  EXPECT_FALSE(holds(project().graph.hubs[0].matches, frame));
  EXPECT_TRUE(project().graph.hubs[0].added.empty());
  EXPECT_TRUE(project().graph.hubs[0].removed.empty());
}

TEST_F(ProjectEditWalk, RemovedMatchStaysRemovedAndMoveMatchMovesIt) {
  const Hub& hub = project().graph.hubs[0];
  const int gone = hub.matches[1] == hub.base ? hub.matches[2] : hub.matches[1];
  ASSERT_TRUE(remove_match(project(), features(), 0, gone));
  EXPECT_FALSE(holds(project().graph.hubs[0].matches, gone));
  EXPECT_FALSE(some_edge_ends_at(project().graph, gone));
  ASSERT_TRUE(set_thresholds(project(), features(), {}));
  EXPECT_FALSE(holds(project().graph.hubs[0].matches, gone));
  EXPECT_TRUE(holds(project().graph.hubs[0].removed, gone));

  const std::vector<int> matches = project().graph.hubs[0].matches;
  const int from =
      matches.back() == project().graph.hubs[0].base ? matches.front() : matches.back();
  const int to = from - 2;
  ASSERT_TRUE(move_match(project(), features(), 0, from, to));
  EXPECT_FALSE(holds(project().graph.hubs[0].matches, from));
  EXPECT_TRUE(holds(project().graph.hubs[0].matches, to));
  EXPECT_EQ(project().graph.hubs[0].matches.size(), matches.size());
  EXPECT_TRUE(validate_project(project(), "walk"));
}

TEST_F(ProjectEditWalk, RemoveHubRemovesItsEdges) {
  // A second hub half a cycle from the first cuts every cycle in two.
  const Hub first = project().graph.hubs[0];
  const int base = frame_between_matches(first);
  const std::size_t hubs_before = project().graph.hubs.size();
  ASSERT_TRUE(add_hub(project(), features(), base));
  ASSERT_EQ(project().graph.hubs.size(), hubs_before + 1);
  const int added = static_cast<int>(hubs_before);
  const Hub second = project().graph.hubs.back();
  EXPECT_TRUE(second.user_base);
  EXPECT_TRUE(holds(second.matches, base));
  EXPECT_TRUE(std::any_of(project().graph.edges.begin(), project().graph.edges.end(),
                          [&](const Edge& e) { return e.from == added || e.to == added; }));

  ASSERT_TRUE(remove_hub(project(), features(), added));
  EXPECT_EQ(project().graph.hubs.size(), hubs_before);
  for (const Edge& e : project().graph.edges) {
    EXPECT_LT(e.from, static_cast<int>(hubs_before));
    EXPECT_LT(e.to, static_cast<int>(hubs_before));
  }
  for (int m : second.matches)
    if (!holds(first.matches, m)) {
      EXPECT_FALSE(some_edge_ends_at(project().graph, m)) << m;
    }
  EXPECT_TRUE(validate_project(project(), "walk"));
}

TEST_F(ProjectEditWalk, MovedEdgeLeavesItsFatEdgeAndNamesSurvive) {
  const int walk = blendable_fat_edge(project().graph);
  ASSERT_GE(walk, 0);
  ASSERT_TRUE(rename_fat_edge(project(), walk, "walk"));
  const std::size_t members =
      project().graph.fat_edges[static_cast<std::size_t>(walk)].members.size();
  const int moved = project().graph.fat_edges[static_cast<std::size_t>(walk)].members.back();
  const Edge moved_edge = project().graph.edges[static_cast<std::size_t>(moved)];

  ASSERT_TRUE(move_edge_alone(project(), features(), moved));
  const int alone = fat_edge_of(project().graph, moved);
  ASSERT_GE(alone, 0);
  EXPECT_EQ(project().graph.fat_edges[static_cast<std::size_t>(alone)].members.size(), 1u);
  const int named = fat_edge_named(project().graph, "walk");
  ASSERT_GE(named, 0);
  EXPECT_NE(named, alone);
  EXPECT_EQ(project().graph.fat_edges[static_cast<std::size_t>(named)].members.size(), members - 1);

  // A whole rebuild re-applies the move and keeps the name.
  ASSERT_TRUE(set_thresholds(project(), features(), {}));
  const int again = fat_edge_named(project().graph, "walk");
  ASSERT_GE(again, 0);
  EXPECT_EQ(project().graph.fat_edges[static_cast<std::size_t>(again)].members.size(), members - 1);
  int edge = -1;
  for (std::size_t e = 0; e < project().graph.edges.size(); ++e)
    if (project().graph.edges[e].first == moved_edge.first) edge = static_cast<int>(e);
  ASSERT_GE(edge, 0);
  const int still_alone = fat_edge_of(project().graph, edge);
  ASSERT_GE(still_alone, 0);
  EXPECT_EQ(project().graph.fat_edges[static_cast<std::size_t>(still_alone)].members.size(), 1u);

  // And back into the named fat edge.
  ASSERT_TRUE(move_edge(project(), features(), edge, again));
  const int back = fat_edge_named(project().graph, "walk");
  ASSERT_GE(back, 0);
  EXPECT_EQ(fat_edge_of(project().graph, edge), back);
  EXPECT_EQ(project().graph.fat_edges[static_cast<std::size_t>(back)].members.size(), members);
  EXPECT_TRUE(validate_project(project(), "walk"));
}

TEST_F(ProjectEditWalk, RefusalsNameWhatWasExpectedAndChangeNothing) {
  const std::string before = fingerprint(project().graph);
  const int hubs = static_cast<int>(project().graph.hubs.size());
  const int total = clip_first_frames(project()).back();
  const Hub& hub = project().graph.hubs[0];
  expect_refused(add_match(project(), features(), 9, 10),
                 "hub 9 out of range (" + std::to_string(hubs) + " hubs)");
  expect_refused(add_match(project(), features(), 0, total), "outside the corpus");
  expect_refused(add_match(project(), features(), 0, -1), "0.." + std::to_string(total - 1));
  expect_refused(add_match(project(), features(), 0, hub.matches.back()), "already a match");
  expect_refused(remove_match(project(), features(), 0, hub.base), "is the base of hub 0");
  expect_refused(remove_match(project(), features(), 0, frame_between_matches(hub)),
                 "is not a match of hub 0");
  expect_refused(set_base(project(), features(), 0, total + 5), "outside the corpus");
  expect_refused(add_hub(project(), features(), hub.base), "already the base of hub 0");
  expect_refused(remove_hub(project(), features(), -1), "hub -1 out of range");
  const int edges = static_cast<int>(project().graph.edges.size());
  expect_refused(move_edge(project(), features(), edges, 0),
                 "edge " + std::to_string(edges) + " out of range");
  expect_refused(move_edge(project(), features(), 0, fat_edge_of(project().graph, 0)),
                 "is already in fat edge");
  ThresholdChange nan;
  nan.pose_threshold = std::numeric_limits<double>::quiet_NaN();
  expect_refused(set_thresholds(project(), features(), nan), "positive and finite");
  ThresholdChange many;
  many.hubs = kMaxAutomaticHubs + 1;
  expect_refused(set_thresholds(project(), features(), many), "between 0 and");
  ASSERT_TRUE(rename_fat_edge(project(), 0, "walk"));
  if (project().graph.fat_edges.size() > 1) {
    const Status dup = rename_fat_edge(project(), 1, "walk");
    ASSERT_FALSE(dup);
    EXPECT_NE(dup.error().message.find("already the name of fat edge 0"), std::string::npos);
  }
  const Status out = rename_fat_edge(project(), -3, "x");
  ASSERT_FALSE(out);
  EXPECT_NE(out.error().message.find("fat edge -3 out of range"), std::string::npos);
  ASSERT_TRUE(rename_fat_edge(project(), 0, ""));
  EXPECT_EQ(fingerprint(project().graph), before);
}

TEST_F(ProjectEditWalk, ThresholdsLiveInTheProjectAndItsGraphAlike) {
  ThresholdChange change;
  change.pose_threshold = 0.04;
  change.edge_threshold = 0.09;
  ASSERT_TRUE(set_thresholds(project(), features(), change));
  EXPECT_EQ(project().pose_threshold, 0.04);
  EXPECT_EQ(project().edge_threshold, 0.09);
  EXPECT_EQ(project().graph.pose_threshold, 0.04);
  EXPECT_EQ(project().graph.edge_threshold, 0.09);
  EXPECT_TRUE(validate_project(project(), "walk"));
}

// The same edits on real capture: CMU 144_03 (figure-eight walking).
TEST(ProjectEditRealData, EditsOnCmu144) {
  FG_REQUIRE_MOCAP();
  Built b = build_project({test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh"});
  Project& p = b.project;
  ASSERT_FALSE(p.graph.hubs.empty());
  const Hub hub = p.graph.hubs[0];
  ASSERT_GE(hub.matches.size(), 3u);
  const int frame = frame_between_matches(hub);
  ASSERT_TRUE(add_match(p, b.features, 0, frame));
  ASSERT_TRUE(set_thresholds(p, b.features, {}));
  EXPECT_TRUE(holds(p.graph.hubs[0].matches, frame));
  EXPECT_TRUE(some_edge_ends_at(p.graph, frame));

  const int walk = blendable_fat_edge(p.graph);
  ASSERT_GE(walk, 0);
  ASSERT_TRUE(rename_fat_edge(p, walk, "figure_eight"));
  const std::size_t members = p.graph.fat_edges[static_cast<std::size_t>(walk)].members.size();
  const int moved = p.graph.fat_edges[static_cast<std::size_t>(walk)].members.front();
  ASSERT_TRUE(move_edge_alone(p, b.features, moved));
  ASSERT_TRUE(rebuild(p, b.features));
  const int named = fat_edge_named(p.graph, "figure_eight");
  ASSERT_GE(named, 0);
  EXPECT_EQ(p.graph.fat_edges[static_cast<std::size_t>(named)].members.size(), members - 1);
  EXPECT_NE(fat_edge_of(p.graph, moved), named);
  expect_refused(move_match(p, b.features, 0, frame, clip_first_frames(p).back()),
                 "outside the corpus");
  EXPECT_TRUE(validate_project(p, "144_03"));
}

}  // namespace
}  // namespace fg
