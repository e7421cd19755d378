// Several performers in one corpus (issue 8, part 2): HDM05's sneaking
// actors mapped onto one character skeleton share hubs and fat edges, the
// project records the character and the scales, and the compiler plays
// every clip on the one skeleton.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "fatgraph/core/character_mapping.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/distance_matrix.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/project.h"
#include "test_paths.h"

namespace fg {
namespace {

namespace fs = std::filesystem;

// The sneaking clips, as a project at 30 fps (not built yet).
Project sneak_project() {
  Project p;
  // Extensions in any case (one take is .AMC).
  for (const std::string& f :
       test::files_with_extension(test::mocap_dir() + "/sneak/hdm05", ".amc")) {
    ProjectClip c;
    c.path = f;
    p.clips.push_back(c);
  }
  std::sort(p.clips.begin(), p.clips.end(),
            [](const ProjectClip& a, const ProjectClip& b) { return a.path < b.path; });
  return p;
}

// The actor of an HDM05 clip: "bd" in HDM_bd_sneak2StepsLStart_001_120.amc.
std::string actor(const std::string& path) {
  return fs::path(path).filename().string().substr(4, 2);
}

// Per fat edge, member count per actor.
std::vector<std::map<std::string, int>> actors_per_fat_edge(const Project& p, const FatGraph& g) {
  std::vector<std::map<std::string, int>> out;
  for (const FatEdge& e : g.fat_edges) {
    std::map<std::string, int> count;
    for (int m : e.members)
      ++count[actor(
          p.clips[static_cast<std::size_t>(g.edges[static_cast<std::size_t>(m)].clip)].path)];
    out.push_back(count);
  }
  return out;
}

long cross_performer_fat_edges(const std::vector<std::map<std::string, int>>& counts) {
  return std::count_if(counts.begin(), counts.end(), [](const auto& c) { return c.size() >= 2; });
}

std::string describe(const std::vector<std::map<std::string, int>>& counts) {
  std::ostringstream s;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    s << "  fat edge " << k << ":";
    for (const auto& [a, n] : counts[k]) s << " " << a << " " << n;
    s << "\n";
  }
  return s.str();
}

// For every frame of actor `who`, the smallest D to a frame of another
// actor; the median over those frames.
double median_nearest_other_actor(const Project& p, const PoseFeatures& f, const std::string& who) {
  auto d = distance_matrix(f);
  EXPECT_TRUE(d) << d.error().to_string();
  if (!d) return 0.0;
  const int n = f.frame_count();
  std::vector<double> nearest;
  for (int a = 0; a < n; ++a) {
    if (actor(p.clips[static_cast<std::size_t>(f.clip_of(a))].path) != who) continue;
    double best = 1e9;
    for (int b = 0; b < n; ++b)
      if (actor(p.clips[static_cast<std::size_t>(f.clip_of(b))].path) != who)
        best = std::min(best, double((*d)[static_cast<std::size_t>(a) * n + b]));
    nearest.push_back(best);
  }
  const std::size_t half = nearest.size() / 2;
  std::nth_element(nearest.begin(), nearest.begin() + static_cast<long>(half), nearest.end());
  return nearest.empty() ? 0.0 : nearest[half];
}

class Performers : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::mocap_dir().empty()) GTEST_SKIP() << "no real mocap: skipping";
    project_ = sneak_project();
    ASSERT_EQ(project_.clips.size(), 10u);
    // Raw: each actor on its own skeleton (one topology, so the features
    // can still be built), as before the mapping.
    std::vector<Motion> raw;
    for (const ProjectClip& c : project_.clips) {
      auto m = import_motion(c.path, clip_import_options(project_, c));
      ASSERT_TRUE(m) << m.error().to_string();
      raw.push_back(std::move(m->motion));
    }
    auto mapped = import_project_clips(project_);
    ASSERT_TRUE(mapped) << mapped.error().to_string();
    mapped_ = std::move(mapped).value();
    auto rf = build_project_features(project_, raw);
    ASSERT_TRUE(rf) << rf.error().to_string();
    raw_features_ = std::move(rf).value();
    auto mf = build_project_features(project_, mapped_);
    ASSERT_TRUE(mf) << mf.error().to_string();
    mapped_features_ = std::move(mf).value();
  }

  Project project_;
  std::vector<Motion> mapped_;
  PoseFeatures raw_features_, mapped_features_;
};

// Actor bk is 12% shorter in the leg than bd (the character) and dg: raw,
// its poses sit far from theirs; mapped, about as close as bd's and dg's.
TEST_F(Performers, MappingBringsTheShortActorToTheOthers) {
  auto reports = map_project_clips(project_, mapped_);
  ASSERT_TRUE(reports);
  for (const MappingReport& r : *reports) EXPECT_TRUE(r.identical);  // mapped once only
  for (const char* who : {"bd", "bk", "dg"}) {
    const double raw = median_nearest_other_actor(project_, raw_features_, who);
    const double mapped = median_nearest_other_actor(project_, mapped_features_, who);
    std::cout << who << ": median D to the nearest frame of another actor: raw " << raw
              << ", mapped " << mapped << "\n";
    if (std::string(who) == "bk") {
      EXPECT_LT(mapped, 0.8 * raw);
    }
  }
}

// Fat edges across performers: at a pose threshold of 0.07 (the default
// 0.05 is measured on one performer's repeats; see docs/graph.md), at least
// one fat edge holds segments of two actors or more once the clips are
// mapped, where the raw clips give none.
TEST_F(Performers, FatEdgesHoldSegmentsOfSeveralActors) {
  for (double threshold : {kDefaultPoseThreshold, 0.07}) {
    GraphBuildOptions o = graph_build_options(project_);
    o.pose_threshold = threshold;
    o.edge_threshold = threshold * kDefaultEdgeThreshold / kDefaultPoseThreshold;
    auto raw = build_fat_graph(raw_features_, o);
    ASSERT_TRUE(raw) << raw.error().to_string();
    auto mapped = build_fat_graph(mapped_features_, o);
    ASSERT_TRUE(mapped) << mapped.error().to_string();
    const auto raw_counts = actors_per_fat_edge(project_, *raw);
    const auto mapped_counts = actors_per_fat_edge(project_, *mapped);
    std::cout << "pose threshold " << threshold << ", raw: " << raw->hubs.size() << " hubs\n"
              << describe(raw_counts) << "pose threshold " << threshold
              << ", mapped: " << mapped->hubs.size() << " hubs\n"
              << describe(mapped_counts);
    if (threshold > kDefaultPoseThreshold) {
      EXPECT_GE(cross_performer_fat_edges(mapped_counts), 1);
      // The short actor shares a fat edge with another only once mapped.
      auto shares_bk = [](const std::vector<std::map<std::string, int>>& counts) {
        return std::count_if(counts.begin(), counts.end(),
                             [](const auto& c) { return c.size() >= 2 && c.count("bk"); });
      };
      EXPECT_EQ(shares_bk(raw_counts), 0);
      EXPECT_GE(shares_bk(mapped_counts), 1);
    }
  }
}

}  // namespace
}  // namespace fg
