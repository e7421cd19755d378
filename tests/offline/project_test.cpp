#include "fatgraph/offline/project.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/synthetic_walk.h"

namespace fg {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A fresh folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("fg_project_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

void write_text(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Two clips (100 and 80 frames: clip 1 starts at global frame 100), two
// hubs, four edges, three fat edges, two assignments. Load only checks that
// clip files exist, so they are placeholders here.
Project sample_project(const TempDir& dir) {
  write_text(dir.file("clips/a.bvh"), "placeholder");
  write_text(dir.file("b.bvh"), "placeholder");
  Project p;
  ProjectClip a;
  a.path = dir.file("clips/a.bvh");
  a.scale = 0.01;
  a.frames = 100;
  ProjectClip b;
  b.path = dir.file("b.bvh");
  b.source_fps = 120.0;
  b.frames = 80;
  p.clips = {a, b};
  p.fps = 30.0;
  p.window = 9;
  p.joint_weights = {1.0, 0.5, 0.0, 0.25};
  p.height = 1.7;
  p.pose_threshold = 0.055;
  p.edge_threshold = 0.1;
  p.hubs = 2;
  p.min_matches = 3;
  p.min_gap_s = 0.3;
  Hub h0;
  h0.base = 10;
  h0.matches = {10, 40, 70, 110, 150};
  h0.added = {70};
  h0.removed = {55};
  Hub h1;
  h1.base = 130;
  h1.matches = {25, 130};
  h1.user_base = true;
  p.graph.hubs = {h0, h1};
  p.graph.edges = {{0, 10, 41, 0, 0}, {0, 40, 71, 0, 0}, {1, 110, 131, 0, 1}, {1, 130, 151, 1, 0}};
  p.graph.fat_edges = {{0, 0, {0, 1}, "walk"}, {0, 1, {2}, ""}, {1, 0, {3}, "back \"home\""}};
  EdgeAssignment alone;
  alone.clip = 0, alone.first = 40, alone.end = 71, alone.alone = true;
  EdgeAssignment with;
  with.clip = 1, with.first = 110, with.end = 131, with.with_clip = 0, with.with_first = 10,
  with.with_end = 41;
  p.graph.assignments = {alone, with};
  p.graph.pose_threshold = p.pose_threshold;
  p.graph.edge_threshold = p.edge_threshold;
  EdgeParameterSettings foot;
  foot.fat_edge = 0;
  foot.joint = "LeftFoot";
  foot.samples = 120;
  p.parameterization.edges = {foot};
  return p;
}

void expect_same(const Project& a, const Project& b) {
  ASSERT_EQ(a.clips.size(), b.clips.size());
  for (std::size_t i = 0; i < a.clips.size(); ++i) {
    EXPECT_EQ(a.clips[i].path, b.clips[i].path);
    EXPECT_EQ(a.clips[i].scale, b.clips[i].scale);
    EXPECT_EQ(a.clips[i].source_fps, b.clips[i].source_fps);
    EXPECT_EQ(a.clips[i].asf, b.clips[i].asf);
    EXPECT_EQ(a.clips[i].frames, b.clips[i].frames);
  }
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.window, b.window);
  EXPECT_EQ(a.joint_weights, b.joint_weights);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.pose_threshold, b.pose_threshold);
  EXPECT_EQ(a.edge_threshold, b.edge_threshold);
  EXPECT_EQ(a.hubs, b.hubs);
  EXPECT_EQ(a.min_matches, b.min_matches);
  EXPECT_EQ(a.min_gap_s, b.min_gap_s);
  ASSERT_EQ(a.graph.hubs.size(), b.graph.hubs.size());
  for (std::size_t i = 0; i < a.graph.hubs.size(); ++i) {
    EXPECT_EQ(a.graph.hubs[i].base, b.graph.hubs[i].base);
    EXPECT_EQ(a.graph.hubs[i].matches, b.graph.hubs[i].matches);
    EXPECT_EQ(a.graph.hubs[i].added, b.graph.hubs[i].added);
    EXPECT_EQ(a.graph.hubs[i].removed, b.graph.hubs[i].removed);
    EXPECT_EQ(a.graph.hubs[i].user_base, b.graph.hubs[i].user_base);
  }
  ASSERT_EQ(a.graph.edges.size(), b.graph.edges.size());
  for (std::size_t i = 0; i < a.graph.edges.size(); ++i) {
    const Edge &x = a.graph.edges[i], &y = b.graph.edges[i];
    EXPECT_EQ(std::tie(x.clip, x.first, x.end, x.from, x.to),
              std::tie(y.clip, y.first, y.end, y.from, y.to));
  }
  ASSERT_EQ(a.graph.fat_edges.size(), b.graph.fat_edges.size());
  for (std::size_t i = 0; i < a.graph.fat_edges.size(); ++i) {
    const FatEdge &x = a.graph.fat_edges[i], &y = b.graph.fat_edges[i];
    EXPECT_EQ(std::tie(x.from, x.to, x.members, x.name), std::tie(y.from, y.to, y.members, y.name));
  }
  ASSERT_EQ(a.graph.assignments.size(), b.graph.assignments.size());
  for (std::size_t i = 0; i < a.graph.assignments.size(); ++i) {
    const EdgeAssignment &x = a.graph.assignments[i], &y = b.graph.assignments[i];
    EXPECT_EQ(std::tie(x.clip, x.first, x.end, x.alone), std::tie(y.clip, y.first, y.end, y.alone));
    if (!x.alone) {
      EXPECT_EQ(std::tie(x.with_clip, x.with_first, x.with_end),
                std::tie(y.with_clip, y.with_first, y.with_end));
    }
  }
  EXPECT_EQ(a.graph.pose_threshold, b.graph.pose_threshold);
  EXPECT_EQ(a.graph.edge_threshold, b.graph.edge_threshold);
  EXPECT_EQ(a.parameterization, b.parameterization);
}

TEST(Project, SaveLoadRoundTrip) {
  TempDir dir;
  const Project p = sample_project(dir);
  const std::string path = dir.file("walk.fgproj");
  ASSERT_TRUE(save_project(path, p)) << save_project(path, p).error().to_string();
  auto loaded = load_project(path);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  expect_same(p, *loaded);
  // Saving what was loaded gives the same bytes.
  const std::string first = read_text(path);
  ASSERT_TRUE(save_project(path, *loaded));
  EXPECT_EQ(read_text(path), first);
}

TEST(Project, FileLayoutIsReadable) {
  TempDir dir;
  const std::string path = dir.file("walk.fgproj");
  ASSERT_TRUE(save_project(path, sample_project(dir)));
  const std::string text = read_text(path);
  EXPECT_EQ(text.rfind("{\n  \"format\": \"fatgraph-project\",\n  \"version\": 1,", 0), 0u) << text;
  const json j = json::parse(text);
  EXPECT_EQ(j["clips"][0]["path"], "clips/a.bvh");
  EXPECT_EQ(j["clips"][1]["path"], "b.bvh");
  EXPECT_FALSE(j["clips"][1].contains("scale"));
  // Frames are per clip: global 110 is clip 1, frame 10.
  EXPECT_EQ(j["hubs"][0]["matches"][3], (json{{"clip", 1}, {"frame", 10}}));
  EXPECT_EQ(j["edges"][2],
            (json{{"clip", 1}, {"first", 10}, {"last", 30}, {"from", 0}, {"to", 1}}));
  EXPECT_EQ(j["fat_edges"][0]["members"], (json{0, 1}));
}

TEST(Project, RelativePathsFollowTheFolder) {
  TempDir dir;
  const std::string path = dir.file("proj/walk.fgproj");
  fs::create_directories(dir.path() / "proj");
  Project p = sample_project(dir);
  // Clips beside and below the project, and one outside its folder.
  write_text(dir.file("proj/clips/a.bvh"), "x");
  write_text(dir.file("proj/b.bvh"), "x");
  p.clips[0].path = dir.file("proj/clips/a.bvh");
  p.clips[1].path = dir.file("proj/b.bvh");
  ASSERT_TRUE(save_project(path, p));
  const json j = json::parse(read_text(path));
  EXPECT_EQ(j["clips"][0]["path"], "clips/a.bvh");
  EXPECT_EQ(j["clips"][1]["path"], "b.bvh");

  fs::rename(dir.path() / "proj", dir.path() / "moved");
  auto loaded = load_project(dir.file("moved/walk.fgproj"));
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_EQ(loaded->clips[0].path, (dir.path() / "moved/clips/a.bvh").string());
  EXPECT_EQ(loaded->clips[1].path, (dir.path() / "moved/b.bvh").string());

  // A clip outside the folder is written with "..".
  write_text(dir.file("other/c.bvh"), "x");
  loaded->clips[1].path = dir.file("other/c.bvh");
  ASSERT_TRUE(save_project(dir.file("moved/walk.fgproj"), *loaded));
  EXPECT_EQ(json::parse(read_text(dir.file("moved/walk.fgproj")))["clips"][1]["path"],
            "../other/c.bvh");
  auto again = load_project(dir.file("moved/walk.fgproj"));
  ASSERT_TRUE(again) << again.error().to_string();
  EXPECT_EQ(again->clips[1].path, (dir.path() / "other/c.bvh").string());
}

TEST(Project, MinimalHandWrittenFile) {
  TempDir dir;
  write_text(dir.file("a.bvh"), "x");
  const std::string path = dir.file("p.fgproj");
  write_text(path, R"({"format": "fatgraph-project", "version": 1,
    "clips": [{"path": "a.bvh", "frames": 50}],
    "metric": {"fps": 30, "window": 0, "height": 0},
    "build": {"pose_threshold": 0.06, "edge_threshold": 0.09, "hubs": 0, "min_matches": 0, "min_gap_s": 0.3},
    "hubs": [{"base": {"clip": 0, "frame": 5}, "matches": [{"clip": 0, "frame": 5}, {"clip": 0, "frame": 30}]}],
    "edges": [{"clip": 0, "first": 5, "last": 30, "from": 0, "to": 0}],
    "fat_edges": [{"from": 0, "to": 0, "members": [0]}]})");
  auto p = load_project(path);
  ASSERT_TRUE(p) << p.error().to_string();
  EXPECT_EQ(p->graph.hubs[0].matches, (std::vector<int>{5, 30}));
  EXPECT_EQ(p->parameterization, ParameterSettings{});
  EXPECT_TRUE(p->joint_weights.empty());
  // "min_matches", "window" and "height" of 0 are how files said "the
  // builder's rule", "a third of a second" and "measured" before they were
  // optional: read as unset, and written back without the entries.
  EXPECT_FALSE(p->min_matches);
  EXPECT_FALSE(p->window);
  EXPECT_FALSE(p->height);
  ASSERT_TRUE(save_project(path, *p));
  const std::string written = read_text(path);
  EXPECT_EQ(written.find("min_matches"), std::string::npos);
  EXPECT_EQ(written.find("\"window\""), std::string::npos);
  EXPECT_EQ(written.find("\"height\""), std::string::npos);
  auto again = load_project(path);
  ASSERT_TRUE(again) << again.error().to_string();
  EXPECT_FALSE(again->min_matches);
  EXPECT_FALSE(again->window);
  EXPECT_FALSE(again->height);
  EXPECT_EQ(graph_build_options(*again).min_matches, std::nullopt);
  const PoseFeatureOptions features = feature_options(*again);
  EXPECT_FALSE(features.window);
  EXPECT_FALSE(features.height);
}

// Writes the sample project, applies `edit` to its JSON, and loads it.
Error load_edited(const TempDir& dir, const std::function<void(json&)>& edit) {
  const std::string path = dir.file("bad.fgproj");
  EXPECT_TRUE(save_project(path, sample_project(dir)));
  json j = json::parse(read_text(path));
  edit(j);
  write_text(path, j.dump(2));
  auto loaded = load_project(path);
  EXPECT_FALSE(loaded) << "loaded although edited: " << j.dump();
  return loaded ? Error{} : loaded.error();
}

TEST(Project, ErrorNotJsonGivesLine) {
  TempDir dir;
  const std::string path = dir.file("p.fgproj");
  write_text(path, "{\n  \"format\": \"fatgraph-project\",\n  \"version\": 1,\n  oops\n}\n");
  auto p = load_project(path);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().file, path);
  EXPECT_EQ(p.error().line, 4);
  EXPECT_NE(p.error().message.find("not valid JSON"), std::string::npos) << p.error().message;
  EXPECT_EQ(p.error().message.find("json.exception"), std::string::npos) << p.error().message;

  write_text(path, "");
  p = load_project(path);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("not valid JSON"), std::string::npos);

  p = load_project(dir.file("absent.fgproj"));
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("cannot open"), std::string::npos);
}

struct BadCase {
  const char* what;
  std::function<void(json&)> edit;
  const char* expected;  // substring of the message
};

TEST(Project, ValidationErrors) {
  TempDir dir;
  const std::vector<BadCase> cases = {
      {"wrong format", [](json& j) { j["format"] = "something-else"; }, "not a fatgraph project"},
      {"not an object", [](json& j) { j = json::array(); }, "expected an object"},
      {"version too new", [](json& j) { j["version"] = 7; },
       "version 7 is newer than this build of fatgraph reads (version 1"},
      {"version not a number", [](json& j) { j["version"] = "1"; },
       "version: expected an integer, got string"},
      {"missing field", [](json& j) { j["build"].erase("pose_threshold"); },
       "build.pose_threshold: missing"},
      {"missing clips", [](json& j) { j.erase("clips"); }, "clips: missing"},
      {"wrong type", [](json& j) { j["metric"]["fps"] = "thirty"; },
       "metric.fps: expected a number, got string"},
      {"float frame", [](json& j) { j["edges"][0]["first"] = 1.5; },
       "edges[0].first: expected an integer"},
      {"NaN as null", [](json& j) { j["build"]["edge_threshold"] = nullptr; },
       "build.edge_threshold: expected a number, got null"},
      {"unknown key", [](json& j) { j["build"]["pose_treshold"] = 0.1; },
       "build.pose_treshold: unknown key"},
      {"mirrored hubs without mirrored clips", [](json& j) { j["build"]["mirror_hubs"] = true; },
       "build.mirror_hubs: expected mirrored clips"},
      {"mirrored hubs not a flag", [](json& j) { j["build"]["mirror_hubs"] = 1; },
       "build.mirror_hubs: expected"},
      {"clip missing", [](json& j) { j["clips"][1]["path"] = "nowhere/x.bvh"; },
       "clips[1].path: clip file 'nowhere/x.bvh' does not exist"},
      {"frame out of range", [](json& j) { j["hubs"][0]["matches"][3]["frame"] = 80; },
       "hubs[0].matches[3].frame: frame 80 out of range for clip 1 (80 frames: 0..79)"},
      {"negative frame", [](json& j) { j["hubs"][1]["base"]["frame"] = -1; },
       "hubs[1].base.frame: frame -1 out of range"},
      {"clip index out of range", [](json& j) { j["edges"][0]["clip"] = 2; },
       "edges[0].clip: clip 2 out of range (2 clips)"},
      {"edge hub out of range", [](json& j) { j["edges"][1]["to"] = 2; },
       "edges[1].to: hub 2 out of range (2 hubs)"},
      {"fat edge hub out of range", [](json& j) { j["fat_edges"][0]["from"] = -1; },
       "fat_edges[0].from: hub -1 out of range"},
      {"fat edge member out of range", [](json& j) { j["fat_edges"][1]["members"] = {4}; },
       "fat_edges[1].members[0]: edge 4 out of range (4 edges)"},
      {"edge end not a match", [](json& j) { j["edges"][0]["last"] = 41; },
       "edges[0]: last frame a:41 is not a match of hub 0"},
      {"edge start not a match", [](json& j) { j["edges"][3]["from"] = 0; },
       "edges[3]: first frame b:30 is not a match of hub 0"},
      {"edge backwards",
       [](json& j) {
         j["edges"][0]["first"] = 40;
         j["edges"][0]["last"] = 10;
       },
       "edges[0]: first frame must come before last frame"},
      {"duplicate edge",
       [](json& j) {
         j["fat_edges"][0]["members"] = {0, 1, 2};
         j["fat_edges"][0]["to"] = 0;
       },
       "fat_edges[0].members[2]: edge 2 joins hubs 0 -> 1"},
      {"edge in two fat edges",
       [](json& j) {
         j["fat_edges"][1]["members"] = {2};
         j["fat_edges"][2]["members"] = {3, 3};
       },
       "fat_edges[2].members[1]: edge 3 is listed twice"},
      {"edge in two fat edges (other)",
       [](json& j) {
         j["fat_edges"].push_back({{"from", 0}, {"to", 0}, {"members", {1}}});
       },
       "fat_edges[3].members[0]: edge 1 is already a member of fat_edges[0]"},
      {"negative pose threshold", [](json& j) { j["build"]["pose_threshold"] = -0.1; },
       "build.pose_threshold: expected a positive threshold"},
      {"zero edge threshold", [](json& j) { j["build"]["edge_threshold"] = 0; },
       "build.edge_threshold: expected a positive threshold"},
      {"overflowing number",
       [](json& j) { j["metric"]["height"] = std::numeric_limits<double>::infinity(); },
       "metric.height: expected a number, got null"},
      {"negative weight", [](json& j) { j["metric"]["joint_weights"][1] = -1; },
       "metric.joint_weights[1]: expected a weight between 0 and 1e6"},
      // Values that load but whose distances overflow to NaN, or that every
      // later command refuses: refused at load.
      {"tiny height", [](json& j) { j["metric"]["height"] = 1e-21; },
       "metric.height: expected a height between 0.001 and 1000 metres"},
      {"huge scale", [](json& j) { j["clips"][0]["scale"] = 1e308; },
       "clips[0].scale: expected metres per file unit between"},
      {"huge weight", [](json& j) { j["metric"]["joint_weights"][0] = 1e308; },
       "metric.joint_weights[0]: expected a weight between 0 and 1e6"},
      {"window too long", [](json& j) { j["metric"]["window"] = 513; },
       "metric.window: expected a frame count from 1 to 512"},
      {"too many hubs", [](json& j) { j["build"]["hubs"] = 1000; },
       "build.hubs: expected 0 (automatic) or a count up to 64"},
      {"rate too high", [](json& j) { j["metric"]["fps"] = 1e6; }, "metric.fps"},
      {"huge gap", [](json& j) { j["build"]["min_gap_s"] = 8e7; }, "build.min_gap_s"},
      {"frames overflow",
       [](json& j) {
         j["clips"][0]["frames"] = 2147483647;
         j["clips"][1]["frames"] = 2147483647;
       },
       "clips[0].frames: the clips hold more than 2147483646 frames"},
      {"NUL in a path", [](json& j) { j["clips"][0]["path"] = std::string("a\0b.bvh", 7); },
       "clips[0].path: 'a\\x00b.bvh' contains a NUL byte"},
      {"clip is a folder", [](json& j) { j["clips"][0]["path"] = "clips"; },
       "clips[0].path: clip file 'clips' is a folder, not a file"},
      {"base not a match", [](json& j) { j["hubs"][1]["matches"].erase(1); },
       "hubs[1].matches: must hold the base frame b:30"},
      {"matches unsorted",
       [](json& j) { std::swap(j["hubs"][0]["matches"][0], j["hubs"][0]["matches"][1]); },
       "hubs[0].matches[1]: frames must be in increasing order"},
      {"removed still a match",
       [](json& j) {
         j["hubs"][0]["removed"] = {{{"clip", 0}, {"frame", 40}}};
       },
       "hubs[0].removed[0]: a:40 was removed by hand but is still among the matches"},
      {"assignment without target", [](json& j) { j["assignments"][1].erase("with"); },
       "assignments[1].with: missing"},
      {"parameterization not an object", [](json& j) { j["parameterization"] = 3; },
       "parameterization: expected an object, got number"},
      {"parameterization grid too small",
       [](json& j) {
         j["parameterization"] = json{{"edges", json::array({json{{"fat_edge", 0}, {"grid", 1}}})}};
       },
       "parameterization.edges[0].grid: expected 2 to 256"},
      {"parameterization fat edge out of range",
       [](json& j) {
         j["parameterization"] = json{{"edges", json::array({json{{"fat_edge", 4}}})}};
       },
       "parameterization.edges[0].fat_edge: expected 0 to 2"},
      // The file's settings are checked where validate_project checks them:
      // after the metric, before the hubs.
      {"metric before parameterization",
       [](json& j) {
         j["metric"]["fps"] = -1.0;
         j["parameterization"] = 3;
       },
       "metric.fps: expected a frame rate in (0, 10000]"},
      {"parameterization before hubs",
       [](json& j) {
         j["hubs"][1]["matches"].erase(1);
         j["parameterization"] = json{{"automatic", 1}};
       },
       "parameterization.automatic: expected true or false"},
      {"no clips", [](json& j) { j["clips"] = json::array(); },
       "clips: a project needs at least one clip"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    const Error e = load_edited(dir, c.edit);
    EXPECT_EQ(e.file, dir.file("bad.fgproj"));
    EXPECT_NE(e.message.find(c.expected), std::string::npos) << "message: " << e.message;
  }
}

TEST(Project, OverflowingLiteralIsRefused) {
  TempDir dir;
  const std::string path = dir.file("bad.fgproj");
  ASSERT_TRUE(save_project(path, sample_project(dir)));
  std::string text = read_text(path);
  const auto at = text.find("\"height\": 1.7");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 13, "\"height\": 1e999");
  write_text(path, text);
  auto p = load_project(path);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("number overflow parsing '1e999'"), std::string::npos)
      << p.error().to_string();
  EXPECT_EQ(p.error().message.find("json.exception"), std::string::npos) << p.error().to_string();
}

TEST(Project, DeepNestingIsRefusedQuickly) {
  TempDir dir;
  const std::string path = dir.file("deep.fgproj");
  ASSERT_TRUE(save_project(path, sample_project(dir)));
  std::string text = read_text(path);
  const auto at = text.find("\"parameterization\": ");
  ASSERT_NE(at, std::string::npos);
  for (const int depth : {100, 10000, 200000}) {
    SCOPED_TRACE(depth);
    std::string deep;
    for (int i = 0; i < depth; ++i) deep += "{\"a\": ";
    deep += "{}";
    deep += std::string(static_cast<std::size_t>(depth), '}');
    write_text(path, text.substr(0, at) + "\"parameterization\": " + deep + "\n}\n");
    auto p = load_project(path);
    ASSERT_FALSE(p);
    EXPECT_NE(p.error().message.find("nested more than 64 levels"), std::string::npos)
        << p.error().message;
  }
  // Deep but within the limit: parsed, then refused by the schema (the
  // parameterization settings have no key "a"), not by the depth check.
  std::string nested = "{}";
  for (int i = 0; i < 50; ++i) nested = "{\"a\": " + nested + "}";
  write_text(path, text.substr(0, at) + "\"parameterization\": " + nested + "\n}\n");
  auto p = load_project(path);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("parameterization: unknown key \"a\""), std::string::npos)
      << p.error().message;
}

TEST(Project, DuplicateKeysAreRefused) {
  TempDir dir;
  const std::string path = dir.file("dup.fgproj");
  ASSERT_TRUE(save_project(path, sample_project(dir)));
  std::string text = read_text(path);
  const auto at = text.find("\"window\": 9");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, "\"window\": 9, \"window\": 10");
  write_text(path, text);
  auto p = load_project(path);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("the key 'window' appears twice"), std::string::npos)
      << p.error().message;
}

// The typed settings of an in-memory project get the file reader's checks
// and messages before a save, and are written as the file keeps them.
TEST(Project, ParameterizationInMemory) {
  TempDir dir;
  Project p = sample_project(dir);
  p.parameterization.edges[0].grid = 1;
  Status st = validate_project(p, "mem");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().file, "mem");
  EXPECT_EQ(st.error().message, "parameterization.edges[0].grid: expected 2 to 256");
  p.parameterization.edges[0].grid = 32;
  p.parameterization.edges.push_back(p.parameterization.edges[0]);
  st = validate_project(p, "mem");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().message, "parameterization.edges[1].fat_edge: fat edge 0 is listed twice");
  p.parameterization.edges[1].fat_edge = 3;
  st = save_project(dir.file("p.fgproj"), p);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().message, "parameterization.edges[1].fat_edge: expected 0 to 2");
  EXPECT_FALSE(fs::exists(dir.file("p.fgproj")));

  p.parameterization.edges[1].fat_edge = 2;
  p.parameterization.edges[1].time = 12.5;
  p.parameterization.automatic = false;
  ASSERT_TRUE(save_project(dir.file("p.fgproj"), p));
  const json j = json::parse(read_text(dir.file("p.fgproj")));
  EXPECT_EQ(j["parameterization"]["automatic"], false);
  EXPECT_EQ(j["parameterization"]["edges"][0], (json{{"fat_edge", 0},
                                                     {"enabled", true},
                                                     {"joint", "LeftFoot"},
                                                     {"samples", 120},
                                                     {"grid", 32},
                                                     {"seed", 1},
                                                     {"extrapolate", false},
                                                     {"extrapolation_bound", 0.3}}));
  EXPECT_EQ(j["parameterization"]["edges"][1]["time"], 12.5);
  auto back = load_project(dir.file("p.fgproj"));
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->parameterization, p.parameterization);

  // The default settings are written as a new project always wrote them.
  p.parameterization = {};
  ASSERT_TRUE(save_project(dir.file("p.fgproj"), p));
  EXPECT_NE(read_text(dir.file("p.fgproj")).find("\"parameterization\": {}"), std::string::npos);
}

TEST(Project, OnlyRegularFilesAreRead) {
  TempDir dir;
  for (const std::string& path : {std::string("/dev/zero"), dir.path().string()}) {
    auto p = load_project(path);
    ASSERT_FALSE(p);
    EXPECT_NE(p.error().message.find("cannot open the project file"), std::string::npos)
        << p.error().message;
  }
}

TEST(Project, AbsolutePathsStayAbsolute) {
  TempDir dir;
  const std::string path = dir.file("proj/walk.fgproj");
  fs::create_directories(dir.path() / "proj");
  Project p = sample_project(dir);
  p.clips[0].path_absolute = true;
  ASSERT_TRUE(save_project(path, p));
  json j = json::parse(read_text(path));
  EXPECT_EQ(j["clips"][0]["path"], fs::path(dir.file("clips/a.bvh")).generic_string());
  EXPECT_EQ(j["clips"][1]["path"], "../b.bvh");
  auto loaded = load_project(path);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_TRUE(loaded->clips[0].path_absolute);
  EXPECT_FALSE(loaded->clips[1].path_absolute);
  ASSERT_TRUE(save_project(path, *loaded));
  j = json::parse(read_text(path));
  EXPECT_EQ(j["clips"][0]["path"], fs::path(dir.file("clips/a.bvh")).generic_string());
}

TEST(Project, ReachedThroughASymlinkFindsClipsBesideTheRealFile) {
  TempDir dir;
  const std::string real = dir.file("real.fgproj");
  ASSERT_TRUE(save_project(real, sample_project(dir)));  // clips/a.bvh and b.bvh beside it
  fs::create_directories(dir.path() / "sym");
  const std::string link = dir.file("sym/link.fgproj");
  fs::create_symlink(real, link);
  auto loaded = load_project(link);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_EQ(loaded->clips[1].path, dir.file("b.bvh"));
  // Saving through the link rewrites the real file and keeps the link.
  loaded->graph.fat_edges[1].name = "through";
  ASSERT_TRUE(save_project(link, *loaded));
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_NE(read_text(real).find("through"), std::string::npos);
  EXPECT_EQ(json::parse(read_text(real))["clips"][1]["path"], "b.bvh");

  // A folder reached through a link: clips beside the project stay "b.bvh".
  const fs::path linked_dir = dir.path() / "linked";
  fs::create_directory_symlink(dir.path(), linked_dir);
  Project p = sample_project(dir);
  p.clips[1].path = (linked_dir / "b.bvh").string();
  ASSERT_TRUE(save_project((linked_dir / "p.fgproj").string(), p));
  EXPECT_EQ(json::parse(read_text(dir.file("p.fgproj")))["clips"][1]["path"], "b.bvh");
}

TEST(Project, SaveRefusesAFileChangedSinceItWasRead) {
  TempDir dir;
  const std::string path = dir.file("walk.fgproj");
  ASSERT_TRUE(save_project(path, sample_project(dir)));
  FileStamp first, second;
  auto a = load_project(path, &first);
  auto b = load_project(path, &second);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(first, second);
  a->graph.fat_edges[1].name = "renamed";
  ASSERT_TRUE(save_project(path, *a, &first));
  // The second reader read the old version: its save would lose the rename.
  b->pose_threshold = 0.07;
  auto st = save_project(path, *b, &second);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("changed since it was read"), std::string::npos)
      << st.error().message;
  EXPECT_NE(read_text(path).find("renamed"), std::string::npos);
}

TEST(Project, NonUtf8TextIsRefusedOnSave) {
  TempDir dir;
  Project p = sample_project(dir);
  p.graph.fat_edges[0].name = "l\xe4ufer";
  auto st = save_project(dir.file("u.fgproj"), p);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("fat_edges[0].name: 'l\\xe4ufer' is not valid UTF-8"),
            std::string::npos)
      << st.error().message;
  EXPECT_FALSE(fs::exists(dir.file("u.fgproj")));
}

TEST(Project, SaveRefusesInvalidAndKeepsOldFile) {
  TempDir dir;
  const std::string path = dir.file("walk.fgproj");
  Project p = sample_project(dir);
  ASSERT_TRUE(save_project(path, p));
  const std::string before = read_text(path);

  p.pose_threshold = std::nan("");
  auto st = save_project(path, p);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("build.pose_threshold"), std::string::npos)
      << st.error().message;
  p.pose_threshold = 0.06;
  p.graph.fat_edges[0].members.push_back(7);
  st = save_project(path, p);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("edge 7 out of range"), std::string::npos)
      << st.error().message;
  EXPECT_EQ(read_text(path), before);

  // No temporary file is left beside it, after success or failure.
  ASSERT_TRUE(save_project(path, sample_project(dir)));
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();

  // A folder that does not exist: an error, nothing created.
  st = save_project(dir.file("no/such/dir/p.fgproj"), sample_project(dir));
  EXPECT_FALSE(st);
  EXPECT_FALSE(fs::exists(dir.path() / "no"));
}

TEST(Project, ValidateInMemory) {
  TempDir dir;
  Project p = sample_project(dir);
  EXPECT_TRUE(validate_project(p, "mem"));
  p.graph.edges[0].end = 101;  // ends on clip 1's first frame: crosses clips
  auto st = validate_project(p, "mem");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().file, "mem");
  EXPECT_NE(st.error().message.find("edges[0]: frames 10..100 are not inside clip 0"),
            std::string::npos)
      << st.error().message;
}

TEST(Project, ParseFrameRef) {
  TempDir dir;
  Project p = sample_project(dir);
  EXPECT_EQ(clip_first_frames(p), (std::vector<int>{0, 100, 180}));
  auto ok = [&](const char* text) {
    auto r = parse_frame_ref(p, text);
    EXPECT_TRUE(r) << text << ": " << r.error().message;
    return r ? *r : -1;
  };
  EXPECT_EQ(ok("0:5"), 5);
  EXPECT_EQ(ok("1:0"), 100);
  EXPECT_EQ(ok("a:99"), 99);
  EXPECT_EQ(ok("b:79"), 179);
  auto bad = [&](const char* text, const char* expected) {
    auto r = parse_frame_ref(p, text);
    ASSERT_FALSE(r) << text;
    EXPECT_NE(r.error().message.find(expected), std::string::npos)
        << text << ": " << r.error().message;
  };
  bad("b:80", "frame 80 out of range for clip 1 (80 frames: 0..79)");
  bad("0:-1", "out of range");
  bad("2:0", "clip index 2 out of range (2 clips)");
  bad("c:1", "no clip named 'c' (clips: a, b)");
  bad("a", "expected CLIP:FRAME");
  bad(":3", "expected CLIP:FRAME");
  bad("a:", "expected CLIP:FRAME");
  bad("a:1x", "expected an integer frame");
  bad("99999999999:1", "out of range");
  bad("0:99999999999", "out of range");
  p.clips[1].path = dir.file("other/a.bvh");
  bad("a:1", "both have the stem 'a'; use the clip index");

  EXPECT_EQ(format_frame_ref(p, 100), "1:0");  // stem no longer unique
  p = sample_project(dir);
  EXPECT_EQ(format_frame_ref(p, 0), "a:0");
  EXPECT_EQ(format_frame_ref(p, 179), "b:79");
  for (int f : {0, 57, 99, 100, 179}) EXPECT_EQ(ok(format_frame_ref(p, f).c_str()), f);
}

TEST(Project, ImportClipsChecksFrameCounts) {
  TempDir dir;
  SyntheticWalkOptions wo;
  wo.steps = 4;
  auto walk = generate_synthetic_walk(wo);
  ASSERT_TRUE(walk);
  const std::string clip = dir.file("walk.bvh");
  ASSERT_TRUE(save_bvh(clip, walk->motion));
  Project p;
  p.clips.push_back({clip, std::nullopt, std::nullopt, "", 0});
  auto clips = import_project_clips(p);
  ASSERT_TRUE(clips) << clips.error().to_string();
  ASSERT_EQ(clips->size(), 1u);
  EXPECT_EQ((*clips)[0].frame_count, walk->motion.frame_count);

  p.clips[0].frames = walk->motion.frame_count;
  double last_progress = 0.0;
  clips = import_project_clips(p, [&](double f) { last_progress = f; });
  ASSERT_TRUE(clips);
  EXPECT_EQ(last_progress, 1.0);
  auto features = build_project_features(p, *clips);
  ASSERT_TRUE(features) << features.error().to_string();
  EXPECT_EQ(features->frame_count(), walk->motion.frame_count);

  p.clips[0].frames = walk->motion.frame_count + 3;
  clips = import_project_clips(p);
  ASSERT_FALSE(clips);
  EXPECT_EQ(clips.error().file, clip);
  EXPECT_NE(clips.error().message.find("changed since the build"), std::string::npos)
      << clips.error().message;
}

TEST(Project, BuildOptionsFromProject) {
  TempDir dir;
  const Project p = sample_project(dir);
  const GraphBuildOptions o = graph_build_options(p);
  EXPECT_EQ(o.pose_threshold, 0.055);
  EXPECT_EQ(o.edge_threshold, 0.1);
  EXPECT_EQ(o.hubs, 2);
  EXPECT_EQ(o.min_matches, 3);
  EXPECT_EQ(o.base_frames, (std::vector<int>{130}));
  EXPECT_EQ(min_gap_frames(p), 9);
  const ImportOptions io = clip_import_options(p, p.clips[1]);
  EXPECT_EQ(io.fps, 30.0);
  EXPECT_EQ(io.source_fps, 120.0);
  EXPECT_FALSE(io.scale);
}

}  // namespace
}  // namespace fg
