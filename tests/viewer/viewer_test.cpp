// The viewer: its logic without a display (input mapping, scripts, camera
// rays, play state), and the real window under xvfb-run driven by a script
// (report and screenshot checked) where a display server can be started.
#include <gtest/gtest.h>
#include <stb_image.h>  // Debian's libstb provides the implementation

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "camera.h"
#include "fatgraph/runtime/asset_file.h"
#include "play_model.h"
#include "runtime_fixtures.h"
#include "viewer_run.h"
#include "viewer_script.h"

namespace fg::viewer {
namespace {

namespace fs = std::filesystem;

const test::CompiledCorpus& walk() {
  static const test::CompiledCorpus c = test::synthetic_walk_asset();
  return c;
}

TEST(ViewerInput, DeadZoneKeepsTheFullRange) {
  EXPECT_EQ(apply_dead_zone(0.1f), 0.0f);
  EXPECT_EQ(apply_dead_zone(-0.15f), 0.0f);
  EXPECT_FLOAT_EQ(apply_dead_zone(1.0f), 1.0f);
  EXPECT_FLOAT_EQ(apply_dead_zone(-1.0f), -1.0f);
  EXPECT_NEAR(apply_dead_zone(0.575f), 0.5f, 1e-5f);
  EXPECT_EQ(apply_dead_zone(NAN), 0.0f);
}

TEST(ViewerScript, ParsesEveryEventAndNamesBadLines) {
  auto s = parse_viewer_script(
      "# a tour\nat 1 stick 0.5 -1\nat 0 key 1\nat 2 click 640 360\nat 3 screenshot a.png\n"
      "at 4 crowd 100\nat 5 action walk\nat 6 control 0 0.5\nat 7 target 1 0.9 2\nat 8 key LEFT\n",
      "tour.txt");
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_EQ(s->size(), 9u);
  EXPECT_EQ((*s)[0].kind, ViewerEvent::Kind::kKey);  // sorted by time
  EXPECT_EQ((*s)[1].kind, ViewerEvent::Kind::kStick);
  EXPECT_FLOAT_EQ((*s)[1].b, -1.0f);
  EXPECT_EQ((*s)[3].text, "a.png");
  for (const char* bad : {"at 1 stick 2 0", "at x key 1", "at 1 key Q", "at 1 jump", "hello",
                          "at 1 click 3", "at 1 crowd -4"}) {
    auto r = parse_viewer_script(std::string("\n") + bad + "\n", "bad.txt");
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().to_string().find("bad.txt:2"), std::string::npos) << r.error().to_string();
  }
}

TEST(ViewerCamera, PixelRayThroughTheCentreHitsTheTarget) {
  OrbitCamera cam;
  cam.target = {1.0f, 0.5f, -2.0f};
  cam.distance = 4.0f;
  const Ray r = pixel_ray(cam.view(), cam.projection(16.0f / 9.0f), 640, 360, 1280, 720);
  const Vec3 to = normalize(cam.target - cam.eye());
  EXPECT_GT(dot(r.direction, to), 0.9999f);
  Vec3 hit;
  ASSERT_TRUE(intersect_plane(r, {0, 0, 0}, {0, 1, 0}, hit));
  EXPECT_NEAR(hit.y, 0.0f, 1e-4f);
  cam.zoom(100.0f);
  EXPECT_GE(cam.distance, 0.8f);
}

TEST(ViewerPlay, StickRightTurnsRightAndKeysMoveTheControlSmoothly) {
  const rt::Asset& a = walk().asset;
  for (float side : {1.0f, -1.0f}) {
    PlayModel play(a);
    play.set_stick(side, 0.5f);
    for (int f = 0; f < 300; ++f) play.update(1.0f / 60.0f);
    // + heading is a left turn (about +Y); the stick's right is u > 0.
    EXPECT_LT(side * play.total_turn(), -0.3f) << side;
  }
  PlayModel play(a);
  play.hold_keys(1.0f, 0.0f, 0.1f);
  EXPECT_NEAR(play.control_u(), kKeyControlSpeed * 0.1f, 1e-6f);
  for (int k = 0; k < 100; ++k) play.hold_keys(1.0f, -1.0f, 0.1f);
  EXPECT_EQ(play.control_u(), 1.0f);
  EXPECT_EQ(play.control_v(), -1.0f);
  play.center_control();
  EXPECT_EQ(play.control_u(), 0.0f);
}

TEST(ViewerPlay, ActionSlotsAndAGroundClickMakeTheNextStepLandThere) {
  const rt::Asset& a = walk().asset;
  PlayModel play(a);
  const auto slots = play.action_slots();
  ASSERT_EQ(slots.size(), 1u);  // the walk's one fat edge
  EXPECT_NE(slots[0].label.find("1: "), std::string::npos);
  EXPECT_TRUE(play.press_action(0));
  EXPECT_FALSE(play.press_action(5));
  // Click the ground ahead of where the step ends, through a camera.
  Vec3 end;
  float heading;
  play.character().predicted_edge_end(end, heading);
  const rt::ParameterSpace* s = rt::find_parameter_space(a, 0);
  const Vec3 local = rt::plane_to_position(*s, rt::control_to_plane(*s, 0.0f, 0.0f));
  const float c = std::cos(heading), sn = std::sin(heading);
  const Vec3 aim = end + Vec3{c * local.x + sn * local.z, 0.0f, -sn * local.x + c * local.z};
  const Vec3 eye = aim + Vec3{0.0f, 3.0f, 3.0f};
  ASSERT_TRUE(play.click({eye, normalize(aim - eye)}));
  ASSERT_TRUE(play.has_target());
  EXPECT_NEAR(play.target().x, aim.x, 1e-3f);
  EXPECT_NEAR(play.target().z, aim.z, 1e-3f);
  // Play two steps: the one playing, then the aimed one.
  const std::size_t before = play.played().size();
  for (int f = 0; f < 600 && play.played().size() < before + 2; ++f) play.update(1.0f / 60.0f);
  ASSERT_GE(play.played().size(), before + 2);
  const Vec3 root = play.character().edge_start_position();
  EXPECT_LT(std::hypot(root.x - aim.x, root.z - aim.z), 0.05f * a.height());
}

TEST(ViewerPlay, CrowdWalksOnAllCores) {
  // Enough characters for ten chunks a frame (the crowd hands out 32 at a
  // time), so that every thread has work to claim.
  PlayModel play(walk().asset);
  play.set_crowd(300, 3);
  ASSERT_EQ(play.crowd_size(), 300);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(play.crowd()->threads(), cores);
  std::vector<Vec3> start;
  for (const rt::Character& ch : play.crowd()->characters()) start.push_back(ch.root().translation);
  int most_threads = 0;
  for (int f = 0; f < 180; ++f) {
    play.update(1.0f / 60.0f);
    most_threads = std::max(most_threads, play.crowd()->threads_used());
  }
  // Three seconds of walking: every character has left its spot (the
  // synthetic walk goes 1.1 to 1.6 m/s; a tight turn still ends 0.8 m away)
  // and its hips stay up.
  const auto chars = play.crowd()->characters();
  for (std::size_t i = 0; i < chars.size(); ++i) {
    const Vec3 p = chars[i].root().translation;
    ASSERT_TRUE(is_finite(p)) << i;
    EXPECT_GT(std::hypot(p.x - start[i].x, p.z - start[i].z), 0.8f) << i;
    EXPECT_GT(p.y, 0.3f * walk().asset.height()) << i;
  }
  // The workers took chunks: not everything ran on the calling thread. A
  // worker woken late (other tests share the cores) may find every chunk
  // gone, so some frames use one thread; a few more frames settle it.
  for (int f = 0; cores > 1 && most_threads < 2 && f < 600; ++f) {
    play.update(1.0f / 60.0f);
    most_threads = std::max(most_threads, play.crowd()->threads_used());
  }
  if (cores > 1) {
    EXPECT_GT(most_threads, 1);
  }
  play.set_crowd(0);
  EXPECT_EQ(play.crowd_size(), 0);
}

#if defined(FATGRAPH_VIEWER) && !defined(FATGRAPH_SANITIZED)
// The window itself under a virtual display: a scripted run, its report and
// its screenshot.
TEST(ViewerWindow, ScriptedRunUnderXvfbTurnsRightAndDrawsTheCharacter) {
  if (!test::have_xvfb_run())
    GTEST_SKIP() << "xvfb-run is not installed (scripts/setup installs it)";
  const fs::path dir =
      fs::temp_directory_path() / ("fatgraph_viewer_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ASSERT_TRUE(rt::save_asset((dir / "walk.fg").string(), walk().asset));
  std::ofstream(dir / "script.txt")
      << "at 0.2 stick 1 0.4\nat 2 screenshot " << (dir / "mid.png").string() << "\n";
  const test::ViewerRun run = test::run_viewer_under_xvfb(
      (dir / "walk.fg").string(),
      "--script '" + (dir / "script.txt").string() + "' --frames 330 --screenshot '" +
          (dir / "end.png").string() + "' --report '" + (dir / "report.json").string() + "'",
      dir / "log.txt");
  if (run.no_opengl()) GTEST_SKIP() << "no OpenGL 3.3 under xvfb here: " << run.log;
  ASSERT_EQ(run.status, 0) << run.log;
  std::ifstream rf(dir / "report.json");
  const auto report = nlohmann::json::parse(rf);
  EXPECT_EQ(report["frames"], 330);
  EXPECT_LT(report["total_turn"].get<double>(), -0.3);  // pushed right: turned right
  EXPECT_GT(report["played"].size(), 2u);
  for (const char* shot : {"mid.png", "end.png"}) {
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load((dir / shot).string().c_str(), &w, &h, &n, 3);
    ASSERT_NE(px, nullptr) << shot;
    EXPECT_EQ(w, 1280);
    EXPECT_EQ(h, 720);
    // The character (blue) near the middle, the UI panel (light, with dark
    // text) at the top left, and not one flat colour.
    int blue = 0, dark_ui = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const unsigned char* p = px + 3 * (y * w + x);
        if (x > w / 4 && x < 3 * w / 4 && p[2] > p[0] + 50 && p[2] > 90) ++blue;
        if (x < 300 && y < 200 && p[0] < 60 && p[1] < 60 && p[2] < 60) ++dark_ui;
      }
    stbi_image_free(px);
    EXPECT_GT(blue, 500) << shot;
    EXPECT_GT(dark_ui, 200) << shot;
  }
  fs::remove_all(dir);
}
#endif

}  // namespace
}  // namespace fg::viewer
