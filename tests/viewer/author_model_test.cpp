// Author mode without a display: a project opened by AuthorModel, its
// timelines, scrubbing, edits through project_edit.h and the atomic save;
// and the window in author mode under xvfb-run.
#include "author_model.h"

#include <gtest/gtest.h>
#include <stb_image.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "viewer_run.h"
#include "viewer_script.h"

namespace fg::viewer {
namespace {

namespace fs = std::filesystem;

// A built project of two generated walks, saved in a fresh folder.
class AuthorProject : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("fg_author_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Project p;
    for (int c = 0; c < 2; ++c) {
      SyntheticWalkOptions o;
      o.steps = 12;
      o.seed = static_cast<std::uint64_t>(c + 1);
      auto walk = generate_synthetic_walk(o);
      ASSERT_TRUE(walk);
      const std::string clip = (dir_ / ("walk" + std::to_string(c) + ".bvh")).string();
      ASSERT_TRUE(save_bvh(clip, walk->motion));
      p.clips.push_back({clip, std::nullopt, std::nullopt, "", 0});
    }
    auto clips = import_project_clips(p);
    ASSERT_TRUE(clips) << clips.error().to_string();
    for (std::size_t c = 0; c < 2; ++c) p.clips[c].frames = (*clips)[c].frame_count;
    auto features = build_project_features(p, *clips);
    ASSERT_TRUE(features);
    auto graph = build_fat_graph(*features, graph_build_options(p));
    ASSERT_TRUE(graph);
    p.graph = std::move(*graph);
    p.pose_threshold = p.graph.pose_threshold;
    p.edge_threshold = p.graph.edge_threshold;
    path_ = (dir_ / "walk.fgproj").string();
    ASSERT_TRUE(save_project(path_, p));
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  AuthorModel open() {
    auto m = AuthorModel::open(path_);
    EXPECT_TRUE(m) << m.error().to_string();
    return std::move(*m);
  }

  fs::path dir_;
  std::string path_;
};

TEST_F(AuthorProject, TimelinesShowEveryHubFrameAndEdgeByFatEdge) {
  AuthorModel m = open();
  const Project& p = m.project();
  const auto lines = m.timelines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].name, "walk0");
  EXPECT_EQ(lines[1].frames, p.clips[1].frames);
  std::size_t marks = 0, segments = 0, matches = 0;
  for (const ClipTimeline& l : lines) {
    marks += l.marks.size();
    segments += l.segments.size();
    for (const TimelineSegment& s : l.segments) {
      EXPECT_EQ(s.fat_edge, fat_edge_of(p.graph, s.edge));
      EXPECT_LT(s.first, s.end - 1);
      EXPECT_LT(s.end - 1, l.frames);
    }
  }
  for (const Hub& h : p.graph.hubs) matches += h.matches.size();
  EXPECT_EQ(marks, matches);
  EXPECT_EQ(segments, p.graph.edges.size());
  // The base is marked once, in clip 1 when the base lies there.
  const int base = p.graph.hubs[0].base;
  const int clip = base >= p.clips[0].frames ? 1 : 0;
  const int local = base - (clip ? p.clips[0].frames : 0);
  EXPECT_EQ(std::count_if(lines[static_cast<std::size_t>(clip)].marks.begin(),
                          lines[static_cast<std::size_t>(clip)].marks.end(),
                          [&](const TimelineMark& k) { return k.base && k.frame == local; }),
            1);
}

TEST_F(AuthorProject, ScrubbingGivesThatFramesPose) {
  AuthorModel m = open();
  auto clips = import_project_clips(m.project());
  ASSERT_TRUE(clips);
  const Motion& walk1 = (*clips)[1];
  for (int frame : {0, 17, walk1.frame_count - 1}) {
    m.scrub(1, frame);
    EXPECT_EQ(m.clip(), 1);
    EXPECT_EQ(m.frame(), frame);
    EXPECT_EQ(m.global_frame(), m.project().clips[0].frames + frame);
    std::vector<Transform> expected(static_cast<std::size_t>(walk1.joint_count()));
    forward_kinematics(walk1, frame, expected);
    const std::vector<Transform> pose = m.pose();
    ASSERT_EQ(pose.size(), expected.size());
    for (std::size_t j = 0; j < pose.size(); ++j)
      EXPECT_LT(length(pose[j].translation - expected[j].translation), 1e-6f) << j;
  }
  m.scrub(1, 0);
  const Vec3 start = m.pose()[0].translation;
  m.scrub(1, 30);
  EXPECT_GT(length(m.pose()[0].translation - start), 0.1f);  // the walk moved on
  m.scrub(5, 100000);                                        // clamped into the last clip
  EXPECT_EQ(m.clip(), 1);
  EXPECT_EQ(m.frame(), walk1.frame_count - 1);
}

TEST_F(AuthorProject, EditsChangeTheProjectAndSaveAtomically) {
  AuthorModel m = open();
  ASSERT_EQ(m.selected_hub(), 0);
  const Hub hub = m.project().graph.hubs[0];
  ASSERT_GE(hub.matches.size(), 3u);
  // A frame halfway between two matches, as a local frame of its clip.
  const int global = (hub.matches[1] + hub.matches[2]) / 2;
  const int clip = global >= m.project().clips[0].frames ? 1 : 0;
  const int local = global - (clip ? m.project().clips[0].frames : 0);
  ASSERT_TRUE(m.add_match(clip, local));
  EXPECT_TRUE(m.dirty());
  const auto& matches = m.project().graph.hubs[0].matches;
  EXPECT_TRUE(std::binary_search(matches.begin(), matches.end(), global));
  EXPECT_NE(m.message().find("added match"), std::string::npos) << m.message();

  // A refusal changes nothing and says why.
  const std::size_t count = m.project().graph.hubs[0].matches.size();
  EXPECT_FALSE(m.add_match(clip, local));
  EXPECT_NE(m.message().find("already a match of hub 0"), std::string::npos) << m.message();
  EXPECT_FALSE(m.add_match(0, 99999));
  EXPECT_NE(m.message().find("out of range for clip 0"), std::string::npos) << m.message();
  EXPECT_EQ(m.project().graph.hubs[0].matches.size(), count);

  // Move it by two frames, then give an edge a fat edge of its own.
  ASSERT_TRUE(m.move_match(clip, local, local + 2));
  EXPECT_TRUE(std::binary_search(m.project().graph.hubs[0].matches.begin(),
                                 m.project().graph.hubs[0].matches.end(), global + 2));
  const std::size_t fats = m.project().graph.fat_edges.size();
  m.select_edge(0);
  ASSERT_TRUE(m.move_edge_alone());
  EXPECT_EQ(m.project().graph.fat_edges.size(), fats + 1);
  ASSERT_TRUE(m.rename(fat_edge_of(m.project().graph, 1), "stride"));

  ASSERT_TRUE(m.save());
  EXPECT_FALSE(m.dirty());
  auto saved = load_project(path_);
  ASSERT_TRUE(saved) << saved.error().to_string();
  EXPECT_TRUE(std::binary_search(saved->graph.hubs[0].matches.begin(),
                                 saved->graph.hubs[0].matches.end(), global + 2));
  EXPECT_EQ(saved->graph.assignments.size(), 1u);
  EXPECT_EQ(saved->graph.fat_edges.size(), fats + 1);
  EXPECT_GE(std::count_if(saved->graph.fat_edges.begin(), saved->graph.fat_edges.end(),
                          [](const FatEdge& f) { return f.name == "stride"; }),
            1);
  // A second save after the first is ours to make.
  ASSERT_TRUE(m.remove_match(clip, local + 2));
  ASSERT_TRUE(m.save());

  // Another program saves meanwhile: this one refuses to replace it.
  auto other = load_project(path_);
  ASSERT_TRUE(other);
  ASSERT_TRUE(save_project(path_, *other));
  ASSERT_TRUE(m.rename(0, "walk"));
  EXPECT_FALSE(m.save());
  EXPECT_TRUE(m.dirty());
}

TEST_F(AuthorProject, RebuildSetsBothThresholds) {
  AuthorModel m = open();
  ASSERT_TRUE(m.rebuild(0.04, 0.09));
  EXPECT_EQ(m.project().pose_threshold, 0.04);
  EXPECT_EQ(m.project().edge_threshold, 0.09);
  EXPECT_FALSE(m.rebuild(-1.0, 0.09));
  EXPECT_EQ(m.project().pose_threshold, 0.04);
  EXPECT_NE(m.message().find("positive"), std::string::npos) << m.message();
}

TEST(ViewerScript, ModeAndScrubEvents) {
  auto s = parse_viewer_script("at 1 mode author\nat 2 scrub 1 40\nat 3 mode parameterize\n",
                               "author.txt");
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_EQ(s->size(), 3u);
  EXPECT_EQ((*s)[0].kind, ViewerEvent::Kind::kMode);
  EXPECT_EQ((*s)[0].text, "author");
  EXPECT_EQ((*s)[1].kind, ViewerEvent::Kind::kScrub);
  EXPECT_EQ((*s)[1].a, 1.0f);
  EXPECT_EQ((*s)[1].b, 40.0f);
  EXPECT_EQ((*s)[2].mode, ViewerMode::kParameterize);
  EXPECT_EQ(parse_viewer_mode("edit"), std::nullopt);
  for (const char* bad :
       {"at 1 mode edit", "at 1 mode", "at 1 scrub 0", "at 1 scrub 0 1.5", "at 1 scrub -1 3",
        "at 1 pointer 3", "at 1 button middle down", "at 1 button left"}) {
    auto r = parse_viewer_script(std::string("\n") + bad + "\n", "bad.txt");
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().to_string().find("bad.txt:2"), std::string::npos) << r.error().to_string();
  }
}

#if defined(FATGRAPH_VIEWER) && !defined(FATGRAPH_SANITIZED)
// The window in author mode: the scrubbed pose and the timelines drawn.
TEST_F(AuthorProject, WindowUnderXvfbDrawsTimelinesAndTheScrubbedPose) {
  if (!test::have_xvfb_run())
    GTEST_SKIP() << "xvfb-run is not installed (scripts/setup installs it)";
  std::ofstream(dir_ / "script.txt") << "at 0.1 scrub 1 20\n";
  const std::string shot = (dir_ / "author.png").string();
  const test::ViewerRun run = test::run_viewer_under_xvfb(
      path_,
      "--mode author --script '" + (dir_ / "script.txt").string() + "' --frames 30 --screenshot '" +
          shot + "' --report '" + (dir_ / "report.json").string() + "'",
      dir_ / "log.txt");
  if (run.no_opengl()) GTEST_SKIP() << "no OpenGL 3.3 under xvfb here: " << run.log;
  ASSERT_EQ(run.status, 0) << run.log;
  std::ifstream rf(dir_ / "report.json");
  const auto report = nlohmann::json::parse(rf);
  EXPECT_EQ(report["mode"], "author");
  EXPECT_EQ(report["author"]["clip"], 1);
  EXPECT_EQ(report["author"]["frame"], 20);
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(shot.c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  // Fat edge 0's orange segments in the timelines along the bottom, the
  // character (blue) above them.
  int orange = 0, blue = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = px + 3 * (y * w + x);
      if (y > h - 150 && p[0] > 200 && p[1] > 90 && p[1] < 150 && p[2] < 70) ++orange;
      if (y < h - 150 && x > w / 4 && x < 3 * w / 4 && p[2] > p[0] + 50 && p[2] > 90) ++blue;
    }
  stbi_image_free(px);
  EXPECT_GT(orange, 2000);
  EXPECT_GT(blue, 500);
}

// The timeline with the mouse, as a person uses it: a right click adds a
// match of the selected hub, dragging that mark moves it, and the scrub
// follows the drag.
TEST_F(AuthorProject, ScriptedMouseOnTheTimelineAddsAndMovesAMatch) {
  if (!test::have_xvfb_run())
    GTEST_SKIP() << "xvfb-run is not installed (scripts/setup installs it)";
  auto run = [&](const std::string& script, const std::string& report) {
    std::ofstream(dir_ / "mouse.txt") << script;
    const std::string cmd = "xvfb-run -a -s '-screen 0 1280x720x24' '" FATGRAPH_VIEWER "' '" +
                            path_ + "' --mode author --script '" + (dir_ / "mouse.txt").string() +
                            "' --frames 60 --report '" + (dir_ / report).string() + "' > '" +
                            (dir_ / "log.txt").string() + "' 2>&1";
    return std::system(cmd.c_str());
  };
  if (run("at 0 mode author\n", "layout.json") != 0) {
    std::ifstream log(dir_ / "log.txt");
    const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    if (text.find("cannot create an OpenGL") != std::string::npos)
      GTEST_SKIP() << "no OpenGL 3.3 under xvfb here: " << text;
    FAIL() << text;
  }
  std::ifstream lf(dir_ / "layout.json");
  const auto layout = nlohmann::json::parse(lf)["author"]["timeline_rows"];
  ASSERT_EQ(layout.size(), 2u);
  const AuthorModel m = open();
  const int first1 = m.project().clips[0].frames, frames1 = m.project().clips[1].frames;
  // Two frames of clip 1 at least 8 frames from every mark of hub 0.
  const Hub& hub = m.project().graph.hubs[0];
  auto clear = [&](int local) {
    return std::none_of(hub.matches.begin(), hub.matches.end(),
                        [&](int g) { return std::abs(g - (first1 + local)) < 8; });
  };
  int added = -1;
  for (int f = 8; f + 3 < frames1 - 8 && added < 0; ++f)
    if (clear(f) && clear(f + 3)) added = f;
  ASSERT_GE(added, 0);
  const int moved = added + 3;
  const double x0 = layout[1]["x"], y0 = layout[1]["y"], width = layout[1]["width"];
  const double per_frame = width / frames1;
  auto x = [&](int f) { return std::to_string(x0 + (f + 0.5) * per_frame); };
  const std::string y = std::to_string(y0 + 11.0);
  ASSERT_EQ(run("at 0.1 pointer " + x(added) + " " + y + "\nat 0.15 button right down\n" +
                    "at 0.2 button right up\nat 0.3 button left down\n" + "at 0.35 pointer " +
                    x(moved) + " " + y + "\nat 0.4 button left up\nat 0.5 mode play\n",
                "mouse.json"),
            0);
  std::ifstream rf(dir_ / "mouse.json");
  const auto report = nlohmann::json::parse(rf);
  // Back in play mode the edited graph was compiled and swapped in.
  EXPECT_EQ(report["mode"], "play");
  EXPECT_EQ(report["asset"]["swaps"], 1) << report["asset"].dump();
  EXPECT_GT(report["asset"]["compiled_revision"].get<int>(), 0);
  EXPECT_FALSE(report["asset"]["compiling"].get<bool>());
  const auto author = report["author"];
  EXPECT_TRUE(author["edited"].get<bool>());
  EXPECT_EQ(author["clip"], 1);
  EXPECT_EQ(author["frame"], moved);
  const auto matches = author["hubs"][0]["matches"].get<std::vector<int>>();
  EXPECT_EQ(matches.size(), hub.matches.size() + 1);
  EXPECT_TRUE(std::binary_search(matches.begin(), matches.end(), first1 + moved));
  EXPECT_FALSE(std::binary_search(matches.begin(), matches.end(), first1 + added));
}
#endif

}  // namespace
}  // namespace fg::viewer
