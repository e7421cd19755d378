// Parameterize mode's model without a display: the offline parameterization
// run off the UI thread, a picked point played through the run time, and
// weights edited directly.
#include "param_model.h"

#include <gtest/gtest.h>
#include <stb_image.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fatgraph/offline/parameter_figure.h"
#include "fatgraph/runtime/asset_file.h"
#include "fatgraph/runtime/parameter_space.h"
#include "runtime_fixtures.h"
#include "viewer_run.h"
#include "viewer_script.h"

namespace fg::viewer {
namespace {

const test::CompiledCorpus& walk() {
  static const test::CompiledCorpus c = test::synthetic_walk_asset();
  return c;
}

// A model of the walk's one fat edge, parameterized (automatic choices).
const ParamModel& parameterized() {
  static ParamModel* model = [] {
    auto* m = new ParamModel(walk().asset);
    m->start();
    EXPECT_TRUE(m->busy());  // on the worker thread
    m->wait();
    return m;
  }();
  return *model;
}

TEST(ViewerParam, RunsOffTheUiThreadAndInstallsTheSpace) {
  const ParamModel& m = parameterized();
  ASSERT_TRUE(m.error().empty()) << m.error();
  ASSERT_NE(m.space(), nullptr);
  EXPECT_FALSE(m.busy());
  EXPECT_EQ(m.installs(), 1);
  EXPECT_EQ(m.edge(), 0);
  EXPECT_TRUE(m.space()->locomotion);  // a walk: the root at the step's end
  EXPECT_EQ(m.space()->space.joint, 0);
  EXPECT_NE(rt::find_parameter_space(m.played_asset(), 0), nullptr);
  // The default pick is the samples' mean, played with its grid weights.
  EXPECT_TRUE(m.has_pick());
  ASSERT_NE(m.character(), nullptr);
}

TEST(ViewerParam, PickedReachableGridPointsAreReachedWithinTheReachTolerance) {
  ParamModel m(walk().asset);
  m.start();
  m.wait();
  ASSERT_NE(m.space(), nullptr) << m.error();
  const Parameterization& p = *m.space();
  const int g = p.space.grid;
  const float tolerance = static_cast<float>(m.options().reach_tolerance) * walk().asset.height();
  int tried = 0;
  for (int j = 1; j < g; j += 5)
    for (int i = 1; i < g; i += 5) {
      if (p.grid_points[static_cast<std::size_t>(j * g + i)].kind != 0) continue;
      const float u = -1.0f + 2.0f * static_cast<float>(i) / static_cast<float>(g - 1);
      const float v = -1.0f + 2.0f * static_cast<float>(j) / static_cast<float>(g - 1);
      m.pick(rt::control_to_plane(p.space, u, v));
      ASSERT_TRUE(m.has_pick());
      EXPECT_LE(m.miss(), tolerance) << "grid point " << i << ", " << j;
      EXPECT_NEAR(length(m.target() - rt::plane_to_position(p.space, m.picked())), 0.0f, 1e-5f);
      ++tried;
    }
  EXPECT_GE(tried, 10);
}

TEST(ViewerParam, TheCharacterPlaysTheEdgeWithThePickedWeightsAndLoops) {
  ParamModel m(walk().asset);
  m.start();
  m.wait();
  ASSERT_NE(m.space(), nullptr) << m.error();
  const rt::ParameterSpace& s = m.space()->space;
  m.pick(rt::control_to_plane(s, 0.0f, 0.0f));
  ASSERT_TRUE(m.picked_reachable());
  // Small steps up to the space's time: the joint is where the sampler's
  // play puts it (the landing point), up to the steps' different rounding.
  rt::Character& c = *m.character();
  const std::uint64_t edge = c.edges_started();
  const float last = static_cast<float>(c.asset().reference_segment(0).frame_count - 1) - 1e-3f;
  const float time = std::min(s.time, last);  // as reached_position clamps it
  while (c.reference_frame() < time - 1e-4f && c.edges_started() == edge) {
    const float dt = std::min(0.25f / static_cast<float>(c.asset().fps()),
                              (time - c.reference_frame()) / c.reference_speed());
    c.update(std::max(dt, 1e-5f));
  }
  ASSERT_EQ(c.edges_started(), edge);
  const Vec3 joint = c.forward_kinematics()[static_cast<std::size_t>(s.joint)].translation;
  EXPECT_LT(length(joint - m.landing()), 0.01f * walk().asset.height());
  // Past the edge's end the model starts it again from the origin.
  for (int f = 0; f < 600 && m.character()->reference_frame() > 1.0f; ++f) m.update(1.0f / 60.0f);
  EXPECT_LT(m.character()->reference_frame(), 1.0f);
  const Vec3 root = m.character()->root().translation;
  EXPECT_LT(std::hypot(root.x, root.z), 0.2f * walk().asset.height());
}

TEST(ViewerParam, EditedWeightsMoveTheLandingPoint) {
  ParamModel m(walk().asset);
  m.start();
  m.wait();
  ASSERT_NE(m.space(), nullptr) << m.error();
  const Parameterization& p = *m.space();
  const std::size_t members = m.weights().size();
  ASSERT_GE(members, 2u);
  // The first samples are the members' own motions (one-hot weights).
  for (std::size_t k : {std::size_t{0}, members - 1}) {
    std::vector<float> w(members, 0.0f);
    w[k] = 2.0f;  // normalised to 1
    ASSERT_TRUE(m.set_weights(w));
    EXPECT_FALSE(m.has_pick());
    EXPECT_FLOAT_EQ(m.weights()[k], 1.0f);
    EXPECT_LT(length(m.landing() - p.samples[k].position), 1e-4f) << k;
  }
  const Vec3 last = m.landing();
  std::vector<float> half(members, 0.0f);
  half[0] = half[members - 1] = 0.5f;
  ASSERT_TRUE(m.set_weights(half));
  EXPECT_GT(length(m.landing() - last), 1e-3f);
  // Refused: the wrong count, a negative weight, nothing.
  EXPECT_FALSE(m.set_weights(std::vector<float>(members + 1, 1.0f)));
  std::vector<float> negative(members, 0.5f);
  negative[0] = -0.2f;
  EXPECT_FALSE(m.set_weights(negative));
  EXPECT_FALSE(m.set_weights(std::vector<float>(members, 0.0f)));
}

TEST(ViewerParam, ChoicesAreCheckedAndAChosenJointAndTimeAreUsed) {
  ParamModel m(walk().asset);
  EXPECT_FALSE(m.set_edge(5));
  EXPECT_FALSE(m.set_time(1e6));
  EXPECT_FALSE(m.set_joint(walk().asset.joint_count()));
  const int joint = walk().asset.joint_count() - 1;  // a leaf, not the automatic root
  ASSERT_TRUE(m.set_joint(joint));
  ASSERT_TRUE(m.set_time(5.0));
  m.start();
  m.wait();
  ASSERT_NE(m.space(), nullptr) << m.error();
  EXPECT_EQ(m.space()->space.joint, joint);
  EXPECT_FLOAT_EQ(m.space()->space.time, 5.0f);
  EXPECT_FALSE(m.space()->automatic_joint);
}

// The figure the viewer draws is the one `fatgraph param` draws: every
// sample, the hull, the triangulation, and cells by their corners' kinds.
TEST(ViewerParam, FigureHasTheSamplesTrianglesAndCellKinds) {
  const ParamModel& m = parameterized();
  const Parameterization& p = *m.space();
  const ParameterFigure fig = parameter_figure(m.asset(), p);
  int dots = 0, lines = 0, cells = 0;
  for (const FigureItem& item : fig.items) {
    dots += item.kind == FigureItem::Kind::kDot;
    lines += item.kind == FigureItem::Kind::kLine;
    cells += item.kind == FigureItem::Kind::kCell;
  }
  const int g = p.space.grid;
  EXPECT_EQ(dots, g * g + static_cast<int>(p.samples.size()));
  EXPECT_GE(lines, 3 * static_cast<int>(p.triangles.size()) + static_cast<int>(p.hull.size()));
  int shaded = 0, reachable = 0;
  for (int j = 0; j + 1 < g; ++j)
    for (int i = 0; i + 1 < g; ++i) {
      const CellKind k = cell_kind(p, i, j);
      shaded += k != CellKind::kOutside;
      reachable += k == CellKind::kReachable;
      if (k == CellKind::kReachable) {
        // Its centre is reachable for the run time too.
        const float u = -1.0f + 2.0f * (static_cast<float>(i) + 0.5f) / static_cast<float>(g - 1);
        const float v = -1.0f + 2.0f * (static_cast<float>(j) + 0.5f) / static_cast<float>(g - 1);
        EXPECT_TRUE(
            rt::is_reachable(m.played_asset(), p.space, rt::control_to_plane(p.space, u, v)));
      }
    }
  EXPECT_EQ(cells, shaded);
  EXPECT_GT(reachable, 0);
  // The frame maps plane points to the picture and back.
  const double x = fig.frame.x(0.3), y = fig.frame.y(-0.2);
  EXPECT_NEAR(fig.frame.a(x), 0.3, 1e-9);
  EXPECT_NEAR(fig.frame.b(y), -0.2, 1e-9);
}

TEST(ViewerParam, ScriptEventsAndModesParse) {
  auto s = parse_viewer_script(
      "at 0 mode parameterize\nat 1 param-edge 2\nat 2 param-joint Hips\nat 3 param-time 12.5\n"
      "at 4 param-pick 0.5 -0.25\nat 5 param-weights 1 0 0.5\n",
      "param.txt");
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_EQ(s->size(), 6u);
  EXPECT_EQ((*s)[0].kind, ViewerEvent::Kind::kMode);
  EXPECT_EQ((*s)[0].mode, ViewerMode::kParameterize);
  EXPECT_EQ((*s)[1].kind, ViewerEvent::Kind::kParamEdge);
  EXPECT_FLOAT_EQ((*s)[1].a, 2.0f);
  EXPECT_EQ((*s)[2].text, "Hips");
  EXPECT_FLOAT_EQ((*s)[3].a, 12.5f);
  EXPECT_FLOAT_EQ((*s)[4].b, -0.25f);
  EXPECT_EQ((*s)[5].values, (std::vector<float>{1.0f, 0.0f, 0.5f}));
  EXPECT_EQ(parse_viewer_mode("author"), ViewerMode::kAuthor);
  EXPECT_EQ(parse_viewer_mode("Play"), std::nullopt);
  for (const char* bad : {"at 1 mode paint", "at 1 param-pick 2 0", "at 1 param-weights",
                          "at 1 param-edge -1", "at 1 param-weights 1 x"}) {
    auto r = parse_viewer_script(std::string("\n") + bad + "\n", "bad.txt");
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().to_string().find("bad.txt:2"), std::string::npos) << r.error().to_string();
  }
}

#if defined(FATGRAPH_VIEWER) && !defined(FATGRAPH_SANITIZED)
// The window in parameterize mode under a virtual display: --mode, a picked
// point by script, the report's landing point, the figure on screen.
TEST(ViewerWindow, ParameterizeModeUnderXvfbPlaysAPickedPointAndDrawsTheSpace) {
  namespace fs = std::filesystem;
  if (!test::have_xvfb_run())
    GTEST_SKIP() << "xvfb-run is not installed (scripts/setup installs it)";
  const fs::path dir = fs::temp_directory_path() / ("fatgraph_param_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ASSERT_TRUE(rt::save_asset((dir / "walk.fg").string(), walk().asset));
  // The viewer builds the same space (same asset, same seed): pick the
  // reachable grid point nearest the centre.
  ParamModel m(walk().asset);
  m.start();
  m.wait();
  ASSERT_NE(m.space(), nullptr);
  const Parameterization& p = *m.space();
  const int g = p.space.grid;
  float pick_u = 0.0f, pick_v = 0.0f, best = 1e9f;
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      const float u = -1.0f + 2.0f * static_cast<float>(i) / static_cast<float>(g - 1);
      const float v = -1.0f + 2.0f * static_cast<float>(j) / static_cast<float>(g - 1);
      if (p.grid_points[static_cast<std::size_t>(j * g + i)].kind == 0 && u * u + v * v < best) {
        best = u * u + v * v;
        pick_u = u;
        pick_v = v;
      }
    }
  ASSERT_LT(best, 1e9f);
  std::ofstream(dir / "script.txt") << "at 0.5 param-pick " << pick_u << " " << pick_v << "\n";
  const test::ViewerRun run =
      test::run_viewer_under_xvfb((dir / "walk.fg").string(),
                                  "--mode parameterize --script '" + (dir / "script.txt").string() +
                                      "' --frames 90 --screenshot '" + (dir / "end.png").string() +
                                      "' --report '" + (dir / "report.json").string() + "'",
                                  dir / "log.txt");
  if (run.no_opengl()) GTEST_SKIP() << "no OpenGL 3.3 under xvfb here: " << run.log;
  ASSERT_EQ(run.status, 0) << run.log;
  std::ifstream rf(dir / "report.json");
  const auto report = nlohmann::json::parse(rf);
  ASSERT_TRUE(report.contains("param")) << report.dump();
  const auto& param = report["param"];
  EXPECT_EQ(param["fat_edge"], 0);
  EXPECT_EQ(param["joint"], walk().asset.skeleton().names[0]);
  EXPECT_GT(param["samples"].get<int>(), 100);
  // The picked point is that grid point, and the joint lands within the
  // reach tolerance of it.
  const rt::PlanePoint want = rt::control_to_plane(p.space, pick_u, pick_v);
  EXPECT_NEAR(param["picked"][0].get<double>(), want.a, 1e-4);
  EXPECT_NEAR(param["picked"][1].get<double>(), want.b, 1e-4);
  EXPECT_TRUE(param["picked_reachable"].get<bool>());
  EXPECT_LE(param["miss"].get<double>(), param["reach_tolerance"].get<double>());
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load((dir / "end.png").string().c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  // The figure in the panel (the reachable cells' pale green, the samples'
  // blue) and the character (blue) in the 3D view on the right.
  int green = 0, blue_panel = 0, blue_scene = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* pixel = px + 3 * (y * w + x);
      const bool blue = pixel[2] > pixel[0] + 50 && pixel[2] > 90;
      if (x < 640 && std::abs(pixel[0] - 204) < 6 && std::abs(pixel[1] - 237) < 6 &&
          std::abs(pixel[2] - 204) < 6)
        ++green;
      if (x < 640 && blue) ++blue_panel;
      if (x >= 640 && blue) ++blue_scene;
    }
  stbi_image_free(px);
  EXPECT_GT(green, 2000);
  EXPECT_GT(blue_panel, 200);
  EXPECT_GT(blue_scene, 300);
  fs::remove_all(dir);
}
#endif

}  // namespace
}  // namespace fg::viewer
