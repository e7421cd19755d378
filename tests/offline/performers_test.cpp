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
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "fatgraph/io/character_mapping.h"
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
    for (const ProjectClip& c : project_.clips) {
      auto m = import_motion(c.path, clip_import_options(project_, c));
      ASSERT_TRUE(m) << m.error().to_string();
      raw_.push_back(std::move(m->motion));
    }
    auto mapped = import_project_clips(project_);
    ASSERT_TRUE(mapped) << mapped.error().to_string();
    mapped_ = std::move(mapped).value();
    auto rf = build_project_features(project_, raw_);
    ASSERT_TRUE(rf) << rf.error().to_string();
    raw_features_ = std::move(rf).value();
    auto mf = build_project_features(project_, mapped_);
    ASSERT_TRUE(mf) << mf.error().to_string();
    mapped_features_ = std::move(mf).value();
  }

  Project project_;
  std::vector<Motion> raw_, mapped_;
  PoseFeatures raw_features_, mapped_features_;
};

// Actor bk's legs are 14% longer than bd's (the character) and dg's: raw,
// its poses sit far from theirs; mapped, about as close as bd's and dg's.
TEST_F(Performers, MappingBringsTheLongLeggedActorToTheOthers) {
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
      // The long-legged actor shares a fat edge with another only once mapped.
      auto shares_bk = [](const std::vector<std::map<std::string, int>>& counts) {
        return std::count_if(counts.begin(), counts.end(),
                             [](const auto& c) { return c.size() >= 2 && c.count("bk"); });
      };
      EXPECT_EQ(shares_bk(raw_counts), 0);
      EXPECT_GE(shares_bk(mapped_counts), 1);
    }
  }
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The compiler gets the raw clips of three actors and a character skeleton
// from another file (actor bk's ASF): it maps them itself, and the asset
// plays one skeleton with the hips of every actor at the character's height.
TEST_F(Performers, CompilerPlaysEveryActorOnTheCharacterSkeleton) {
  project_.skeleton = test::mocap_dir() + "/sneak/hdm05/HDM_bk.asf";
  auto character = import_character_skeleton(project_.skeleton, {});
  ASSERT_TRUE(character) << character.error().to_string();
  auto clips = import_project_clips(project_);
  ASSERT_TRUE(clips) << clips.error().to_string();
  auto features = build_project_features(project_, *clips);
  ASSERT_TRUE(features) << features.error().to_string();
  GraphBuildOptions o = graph_build_options(project_);
  o.pose_threshold = 0.07;
  o.edge_threshold = 0.098;
  auto graph = build_fat_graph(*features, o);
  ASSERT_TRUE(graph) << graph.error().to_string();
  project_.graph = *graph;
  project_.pose_threshold = graph->pose_threshold;
  project_.edge_threshold = graph->edge_threshold;
  for (std::size_t c = 0; c < project_.clips.size(); ++c)
    project_.clips[c].frames =
        features->clip_first(static_cast<int>(c) + 1) - features->clip_first(static_cast<int>(c));

  auto asset = compile_project(project_, raw_, *features);
  ASSERT_TRUE(asset) << asset.error().to_string();
  EXPECT_EQ(asset->skeleton().names, character->names);
  for (int j = 0; j < character->joint_count(); ++j) {
    const Vec3 a = asset->skeleton().offsets[static_cast<std::size_t>(j)];
    const Vec3 b = character->offsets[static_cast<std::size_t>(j)];
    EXPECT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z)
        << character->names[static_cast<std::size_t>(j)];
  }
  // Some played fat edge holds several actors.
  bool mixed = false;
  for (const rt::FatEdge& e : asset->fat_edges()) {
    std::set<std::string> who;
    for (int m = 0; m < e.member_count; ++m) {
      const rt::Segment& seg = asset->segments()[static_cast<std::size_t>(
          asset->members()[static_cast<std::size_t>(e.first_member + m)].segment)];
      who.insert(actor(project_.clips[static_cast<std::size_t>(seg.clip)].path));
    }
    mixed = mixed || who.size() >= 2;
  }
  EXPECT_TRUE(mixed);
  // Hip height per actor: raw, bk's hips are 9-14 cm above bd's and dg's
  // (longer legs); played, all are scaled to the character's legs and what
  // is left is how deep each actor crouches.
  std::map<std::string, std::vector<double>> raw_height, played_height;
  for (std::size_t c = 0; c < raw_.size(); ++c)
    for (int f = 0; f < raw_[c].frame_count; ++f)
      raw_height[actor(project_.clips[c].path)].push_back(raw_[c].root_translation(f).y);
  for (const rt::Segment& seg : asset->segments())
    for (int f = 0; f < seg.frame_count; ++f)
      played_height[actor(project_.clips[static_cast<std::size_t>(seg.clip)].path)].push_back(
          asset->roots()[static_cast<std::size_t>(seg.first_frame + f)].height);
  auto spread = [](const std::map<std::string, std::vector<double>>& heights, const char* what) {
    double low = 1e9, high = -1e9;
    std::cout << "median hip height " << what << ":";
    for (const auto& [who, h] : heights) {
      const double m = median(h);
      std::cout << " " << who << " " << m;
      low = std::min(low, m);
      high = std::max(high, m);
    }
    std::cout << "\n";
    return high - low;
  };
  ASSERT_GE(played_height.size(), 2u);
  const double raw_spread = spread(raw_height, "raw");
  const double played_spread = spread(played_height, "played");
  EXPECT_GT(raw_spread, 0.1);
  EXPECT_LT(played_spread, 0.5 * raw_spread);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The project records the character skeleton, the joint map and each
// clip's root scale; loading reads them back, a recorded scale the clips no
// longer give is refused on import, and malformed entries are named.
TEST_F(Performers, TheProjectRecordsCharacterJointMapAndRootScales) {
  const fs::path dir = fs::temp_directory_path() / ("fg_performers_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  project_.skeleton = test::mocap_dir() + "/sneak/hdm05/HDM_bk.asf";
  project_.skeleton_absolute = true;
  project_.joint_map.entries.push_back({"lthumb", "rthumb_of_no_one", 0});
  // A map entry naming no character joint is refused, naming the entry.
  auto refused = import_project_clips(project_);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("'rthumb_of_no_one' is no joint"), std::string::npos)
      << refused.error().message;
  project_.joint_map.entries = {{"lthumb", "lthumb", 0}};

  auto clips = import_project_clips(project_);
  ASSERT_TRUE(clips) << clips.error().to_string();
  auto reports = map_project_clips(project_, *clips);  // mapped already: all identical
  ASSERT_TRUE(reports);
  std::vector<Motion> raw = raw_;
  auto scales = map_project_clips(project_, raw);
  ASSERT_TRUE(scales) << scales.error().to_string();
  for (std::size_t c = 0; c < project_.clips.size(); ++c) {
    project_.clips[c].frames = (*clips)[c].frame_count;
    project_.clips[c].root_scale = (*scales)[c].root_scale;
    EXPECT_EQ((*scales)[c].root_scale == 1.0, actor(project_.clips[c].path) == "bk");
  }
  const fs::path file = dir / "sneak.fgproj";
  ASSERT_TRUE(save_project(file.string(), project_));
  auto loaded = load_project(file.string());
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_EQ(loaded->skeleton, project_.skeleton);
  ASSERT_EQ(loaded->joint_map.entries.size(), 1u);
  EXPECT_EQ(loaded->joint_map.entries[0].character_name, "lthumb");
  for (std::size_t c = 0; c < project_.clips.size(); ++c)
    EXPECT_EQ(loaded->clips[c].root_scale, project_.clips[c].root_scale);
  const std::string text = read_text(file);
  // Read as JSON, not as text: the writer folds short objects onto one line,
  // so the layout depends on how long the paths are.
  const nlohmann::json saved = nlohmann::json::parse(text);
  ASSERT_TRUE(saved.contains("character")) << text.substr(0, 400);
  EXPECT_EQ(saved["character"],
            nlohmann::json::parse("{\"skeleton\": " + nlohmann::json(project_.skeleton).dump() +
                                  ", \"joint_map\": [[\"lthumb\", \"lthumb\"]]}"))
      << text.substr(0, 400);
  ASSERT_TRUE(save_project(file.string(), *loaded));
  EXPECT_EQ(read_text(file), text);  // the same bytes
  ASSERT_TRUE(import_project_clips(*loaded));

  // A scale the clip no longer gives: the skeleton changed since the build.
  Project changed = *loaded;
  changed.clips[2].root_scale *= 1.01;
  auto stale = import_project_clips(changed);
  ASSERT_FALSE(stale);
  EXPECT_EQ(stale.error().file, project_.clips[2].path);
  EXPECT_NE(stale.error().message.find("root scale"), std::string::npos) << stale.error().message;

  // Malformed entries, named by field.
  struct Bad {
    std::string from, to, says;
  };
  for (const Bad& bad :
       {Bad{"\"root_scale\": " + nlohmann::json(project_.clips[0].root_scale).dump(),
            "\"root_scale\": 0", "clips[0].root_scale: expected a scale between 0.001 and 1000"},
        Bad{"[[\"lthumb\", \"lthumb\"]]", "[[\"lthumb\"]]", "character.joint_map[0]: expected"},
        Bad{"[[\"lthumb\", \"lthumb\"]]", "[[\"lthumb\", \"a\"], [\"lthumb\", \"b\"]]",
            "character.joint_map: entry 1: clip joint 'lthumb' is already mapped on entry 0"},
        Bad{"HDM_bk.asf\"", "HDM_zz.asf\"", "character.skeleton: skeleton file"},
        Bad{"\"character\": {", "\"character\": {\"skeletn\": 1, ",
            "character.skeletn: unknown key"}}) {
    std::string edited = text;
    const std::size_t at = edited.find(bad.from);
    ASSERT_NE(at, std::string::npos) << bad.from;
    edited.replace(at, bad.from.size(), bad.to);
    std::ofstream(file, std::ios::binary | std::ios::trunc) << edited;
    auto r = load_project(file.string());
    ASSERT_FALSE(r) << bad.to;
    EXPECT_NE(r.error().message.find(bad.says), std::string::npos) << r.error().message;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fg
