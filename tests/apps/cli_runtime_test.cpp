// The run-time commands as a user runs them: compile, synth, evaluate and
// bench runtime on the generated walk, and their errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_run.h"
#include "gltf_validator.h"

namespace fg::test {
namespace {

namespace fs = std::filesystem;

class CliRuntime : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        new fs::path(fs::temp_directory_path() / ("fatgraph_cli_rt_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    const std::string d = shq(dir_->string());
    ASSERT_EQ(run_cli("generate-walk -o " + shq((*dir_ / "walk").string()) +
                      " --steps 24 --clips 3 --seed 3")
                  .status,
              0);
    std::string clips;
    for (int c = 0; c < 3; ++c)
      clips += " " + shq((*dir_ / "walk" / ("walk_3_" + std::to_string(c) + ".bvh")).string());
    const CliRun b = run_cli("build" + clips + " -o " + shq(path("walk.fgproj")) + " --quiet");
    ASSERT_EQ(b.status, 0) << b.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string path(const std::string& name) { return (*dir_ / name).string(); }
  // The joints' world positions in one frame of a written BVH (`positions`).
  static nlohmann::json joints_at(const std::string& file, int frame) {
    const CliRun p = run_cli("positions " + shq(file) + " --frame " + std::to_string(frame) +
                             " --scale 1 --json");
    EXPECT_EQ(p.status, 0) << p.err;
    return nlohmann::json::parse(p.out)["joints"];
  }
  static fs::path* dir_;
};
fs::path* CliRuntime::dir_ = nullptr;

TEST_F(CliRuntime, CompileSynthEvaluateEndToEnd) {
  const CliRun c = run_cli("compile " + shq(path("walk.fgproj")) + " -o " + shq(path("walk.fg")) +
                           " --json --quiet");
  ASSERT_EQ(c.status, 0) << c.err;
  const auto cj = nlohmann::json::parse(c.out);
  EXPECT_EQ(cj["hubs"].size(), 1u);
  EXPECT_EQ(cj["fat_edges"].size(), 1u);
  EXPECT_GT(cj["fat_edges"][0]["members"].get<int>(), 20);

  std::ofstream(path("script.txt"))
      << "# weights then a queued action\nat 0 random-weights\nat 1.5 action 0\n";
  const CliRun s = run_cli("synth " + shq(path("walk.fg")) + " --seconds 8 --script " +
                           shq(path("script.txt")) + " -o " + shq(path("out.bvh")) + " --json");
  ASSERT_EQ(s.status, 0) << s.err;
  const auto sj = nlohmann::json::parse(s.out);
  EXPECT_EQ(sj["frames"], 241);
  EXPECT_EQ(sj["nan_frames"], 0);
  EXPECT_GE(sj["segments"].size(), 4u);
  for (const char* key : {"start", "duration", "complete", "shortest_member_s", "longest_member_s",
                          "fat_edge", "name", "nonzero_weights"})
    EXPECT_TRUE(sj["segments"][0].contains(key)) << key;
  // Every complete segment lasts as long as the members it blended.
  for (const auto& seg : sj["segments"]) {
    if (!seg["complete"].get<bool>()) continue;
    EXPECT_GE(seg["duration"].get<double>(), 0.9 * seg["shortest_member_s"].get<double>())
        << seg.dump();
    EXPECT_LE(seg["duration"].get<double>(), 1.1 * seg["longest_member_s"].get<double>())
        << seg.dump();
  }

  // The written BVH opens like any other motion file.
  const CliRun info = run_cli("info --json " + shq(path("out.bvh")));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["frames"], 241);

  const CliRun e = run_cli("evaluate " + shq(path("out.bvh")) + " --against " +
                           shq((*dir_ / "walk" / "walk_3_0.bvh").string()) + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_EQ(ej["synthesized"]["nan_values"], 0);
  EXPECT_GT(ej["synthesized"]["contact_fraction"].get<double>(), 0.2);
  EXPECT_LT(ej["comparison"]["foot_skating_ratio"].get<double>(), 2.0);

  const CliRun bench =
      run_cli("bench runtime " + shq(path("walk.fg")) + " --characters 20 --seconds 0.5 --json");
  ASSERT_EQ(bench.status, 0) << bench.err;
  const auto bj = nlohmann::json::parse(bench.out);
  for (const char* key : {"characters", "threads", "char_frames_per_s", "ns_per_char_frame",
                          "joints", "mean_nonzero_weights", "one_thread"})
    EXPECT_TRUE(bj.contains(key)) << key;
  EXPECT_GT(bj["char_frames_per_s"].get<double>(), 0.0);
}

// synth --root-bone (issue 19): the same play, its path and heading on a
// bone on the floor above the hips; every joint where it was.
TEST_F(CliRuntime, SynthWritesRootMotionOntoARootBone) {
  const std::string asset = path("rooted.fg");
  ASSERT_EQ(
      run_cli("compile " + shq(path("walk.fgproj")) + " -o " + shq(asset) + " --quiet").status, 0);
  const std::string plain = path("plain.bvh"), rooted = path("rooted.bvh");
  ASSERT_EQ(run_cli("synth " + shq(asset) + " --seconds 4 --seed 9 -o " + shq(plain)).status, 0);
  const CliRun r = run_cli("synth " + shq(asset) + " --seconds 4 --seed 9 -o " + shq(rooted) +
                           " --root-bone root");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const int frame : {0, 37, 119}) {
    SCOPED_TRACE(frame);
    auto read = [&](const std::string& file) { return joints_at(file, frame); };
    const auto a = read(plain), b = read(rooted);
    ASSERT_EQ(b.size(), a.size() + 1);
    EXPECT_EQ(b[0]["name"], "root");
    EXPECT_NEAR(b[0]["position"][1].get<double>(), 0.0, 1e-6);  // on the floor
    for (std::size_t j = 0; j < a.size(); ++j) {
      EXPECT_EQ(a[j]["name"], b[j + 1]["name"]);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(a[j]["position"][k].get<double>(), b[j + 1]["position"][k].get<double>(), 1e-4);
    }
  }
  // A name the skeleton has, or one a BVH cannot hold, is refused and
  // nothing is written.
  const std::string none = path("none.bvh");
  const CliRun taken =
      run_cli("synth " + shq(asset) + " --seconds 1 -o " + shq(none) + " --root-bone Hips");
  EXPECT_EQ(taken.status, 1);
  EXPECT_NE(taken.err.find("already has a joint named 'Hips'"), std::string::npos) << taken.err;
  EXPECT_FALSE(fs::exists(none));
}

// synth --no-foot-anchor (issue 17): the root follows the blend alone at
// hubs; the pose is the same, only the root's floor path moves (locking off
// in both, so the IK does not tell them apart).
TEST_F(CliRuntime, SynthWithoutTheFootAnchorMovesOnlyTheRoot) {
  const std::string asset = path("anchor.fg");
  ASSERT_EQ(
      run_cli("compile " + shq(path("walk.fgproj")) + " -o " + shq(asset) + " --quiet").status, 0);
  const std::string anchored = path("anchored.bvh"), loose = path("loose.bvh");
  ASSERT_EQ(
      run_cli("synth " + shq(asset) + " --seconds 4 --seed 3 --no-foot-locking -o " + shq(anchored))
          .status,
      0);
  const CliRun r = run_cli("synth " + shq(asset) + " --seconds 4 --seed 3 --no-foot-locking " +
                           "--no-foot-anchor -o " + shq(loose));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const int frame : {0, 45, 119}) {
    SCOPED_TRACE(frame);
    auto read = [&](const std::string& file) { return joints_at(file, frame); };
    const auto a = read(anchored), b = read(loose);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t j = 1; j < a.size(); ++j)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(a[j]["position"][k].get<double>() - a[0]["position"][k].get<double>(),
                    b[j]["position"][k].get<double>() - b[0]["position"][k].get<double>(), 1e-4);
  }
}

// synth -o X.glb / X.gltf (issue 19): the same play as the BVH, with and
// without the figure, that the Khronos validator passes.
TEST_F(CliRuntime, SynthWritesGltf) {
  const std::string asset = path("gltf.fg");
  ASSERT_EQ(
      run_cli("compile " + shq(path("walk.fgproj")) + " -o " + shq(asset) + " --quiet").status, 0);
  const std::string bvh = path("synth.bvh");
  ASSERT_EQ(run_cli("synth " + shq(asset) + " --seconds 3 --seed 5 -o " + shq(bvh)).status, 0);
  const std::vector<std::string> outputs{path("synth.glb"), path("synth_skin.glb"),
                                         path("synth_skin.gltf")};
  for (const std::string& out : outputs) {
    const bool skin = out.find("skin") != std::string::npos;
    const CliRun r = run_cli("synth " + shq(asset) + " --seconds 3 --seed 5 -o " + shq(out) +
                             (skin ? " --skin" : ""));
    if (says_no_gltf_writer(r)) GTEST_SKIP() << "built without tinygltf: " << r.err;
    ASSERT_EQ(r.status, 0) << r.err;
  }
  // Read back (when this build reads glTF): every joint where the BVH has it.
  if (run_cli("info " + shq(outputs[0])).status == 0) {
    for (const std::string& out : outputs)
      for (const int frame : {0, 45, 90}) {
        SCOPED_TRACE(out + " frame " + std::to_string(frame));
        auto read = [&](const std::string& file) {
          const CliRun p = run_cli("positions " + shq(file) + " --frame " + std::to_string(frame) +
                                   " --scale 1 --json");
          EXPECT_EQ(p.status, 0) << p.err;
          std::map<std::string, nlohmann::json> by_name;
          const nlohmann::json parsed = nlohmann::json::parse(p.out);
          for (const auto& j : parsed["joints"]) by_name[j["name"]] = j;
          return by_name;
        };
        const auto a = read(bvh), b = read(out);
        for (const auto& [name, j] : a) {
          ASSERT_TRUE(b.count(name)) << name;
          for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(b.at(name)["position"][k].get<double>(), j["position"][k].get<double>(),
                        1e-5);
        }
      }
  }
  // --skin is for glTF: refused for a BVH before playing anything.
  const CliRun bad =
      run_cli("synth " + shq(asset) + " --seconds 3 --skin -o " + shq(path("s.bvh")));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("--skin adds a figure to glTF output"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("s.bvh")));

  if (const std::string why = gltf_validator_missing(); !why.empty())
    GTEST_SKIP() << "cannot run the Khronos glTF validator: " << why << ": skipping";
  for (const std::string& out : outputs) {
    const nlohmann::json report = validate_gltf(out);
    ASSERT_FALSE(report.contains("failed")) << report.dump();
    std::cout << fs::path(out).filename().string() << ": " << report["errors"] << " errors, "
              << report["warnings"] << " warnings, " << report["infos"] << " infos, "
              << report["hints"] << " hints\n";
    EXPECT_EQ(report["errors"], 0) << report.dump(1);
    EXPECT_EQ(report["warnings"], 0) << report.dump(1);
  }
}

TEST_F(CliRuntime, BadAssetsAndScriptsAreOneLineErrors) {
  ASSERT_EQ(
      run_cli("compile " + shq(path("walk.fgproj")) + " -o " + shq(path("ok.fg")) + " --quiet")
          .status,
      0);
  // A damaged asset: one byte flipped in the middle.
  {
    std::fstream f(path("ok.fg"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(path("ok.fg")) / 2));
    f.put('\x5a');
  }
  for (const std::string& cmd :
       {"synth " + shq(path("ok.fg")) + " -o " + shq(path("x.bvh")),
        "bench runtime " + shq(path("ok.fg")),
        "synth " + shq(path("walk.fgproj")) + " -o " + shq(path("x.bvh")),
        "synth " + shq(path("missing.fg")) + " -o " + shq(path("x.bvh"))}) {
    const CliRun r = run_cli(cmd);
    EXPECT_EQ(r.status, 1) << cmd;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("fatgraph: error:"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(path("x.bvh")));
  ASSERT_EQ(
      run_cli("compile " + shq(path("walk.fgproj")) + " -o " + shq(path("walk2.fg")) + " --quiet")
          .status,
      0);
  std::ofstream(path("bad.txt")) << "at 0 random-weights\nat 2 dance\n";
  const CliRun bad = run_cli("synth " + shq(path("walk2.fg")) + " --script " +
                             shq(path("bad.txt")) + " -o " + shq(path("x.bvh")));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("bad.txt:2:"), std::string::npos) << bad.err;
  EXPECT_EQ(run_cli("bench runtime " + shq(path("walk2.fg")) + " --weights lots").status, 1);
  EXPECT_EQ(
      run_cli("synth " + shq(path("walk2.fg")) + " --seconds -3 -o " + shq(path("x.bvh"))).status,
      2);
  const CliRun same =
      run_cli("compile " + shq(path("walk.fgproj")) + " -o " + shq(path("walk.fgproj")));
  EXPECT_EQ(same.status, 2);  // a usage error, as every output over an input (issue 20)
  EXPECT_FALSE(fs::exists(path("x.bvh")));
}

#ifdef FATGRAPH_ENGINE_LOOP
// examples/engine_loop (the run time alone, as an engine links it): its
// transform moved by the root motion ends where the character is, and its
// events are JSON lines that say what the walk did.
TEST_F(CliRuntime, EngineLoopExampleMovesItsTransformAndPrintsEvents) {
  const CliRun c =
      run_cli("compile " + shq(path("walk.fgproj")) + " -o " + shq(path("engine.fg")) + " --quiet");
  ASSERT_EQ(c.status, 0) << c.err;
  const CliRun r = run_program(FATGRAPH_ENGINE_LOOP, shq(path("engine.fg")) + " --seconds 20");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::map<std::string, int> seen;
  nlohmann::json summary;
  double last_time = 0.0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);  // every line is JSON
    if (j.contains("summary")) {
      summary = j;
      continue;
    }
    ++seen[j["event"].get<std::string>()];
    EXPECT_GE(j["time"].get<double>(), last_time - 1e-6);
    last_time = j["time"].get<double>();
  }
  ASSERT_FALSE(summary.is_null()) << r.out;
  EXPECT_EQ(summary["frames"], 1200);
  EXPECT_GT(summary["walked"].get<double>(), 5.0);  // it walked
  EXPECT_LT(summary["engine_off_character"].get<double>(), 1e-3);
  // About a step a second: an edge start per hub, and the stick pushed past
  // the pad's edge is reported.
  EXPECT_GE(seen["edge_started"], 10);
  EXPECT_EQ(seen["hub_reached"] + 1, seen["edge_started"]);
  EXPECT_GE(seen["control_clamped"], 1);
  EXPECT_EQ(summary["events"].get<int>(), seen["edge_started"] + seen["hub_reached"] +
                                              seen["control_clamped"] + seen["target_resolved"] +
                                              seen["action_started"]);

  // Its errors: a missing asset is one line and exit 1, a bad flag exit 2.
  const CliRun missing = run_program(FATGRAPH_ENGINE_LOOP, shq(path("none.fg")));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("none.fg"), std::string::npos) << missing.err;
  EXPECT_EQ(run_program(FATGRAPH_ENGINE_LOOP, shq(path("engine.fg")) + " --seconds x").status, 2);
  EXPECT_EQ(run_program(FATGRAPH_ENGINE_LOOP, "--frobnicate").status, 2);
}
#endif

TEST_F(CliRuntime, ParamDrawsSavesAndEvaluatesAndSynthAimsTargets) {
  // param: picture, JSON, and the choice kept in the project.
  ASSERT_TRUE(fs::copy_file(path("walk.fgproj"), path("param.fgproj"),
                            fs::copy_options::overwrite_existing));
  const CliRun p =
      run_cli("param " + shq(path("param.fgproj")) + " --edge 0 --grid 24 --png " +
              shq(path("param.png")) + " --svg " + shq(path("param.svg")) + " --json --quiet");
  ASSERT_EQ(p.status, 0) << p.err;
  const auto pj = nlohmann::json::parse(p.out);
  EXPECT_EQ(pj["grid"], 24);
  EXPECT_TRUE(pj["locomotion"].get<bool>());
  EXPECT_GT(pj["reachable_grid_points"].get<int>(), 50);
  for (const char* key : {"joint", "time", "residual", "axis_u", "axis_v", "extent"})
    EXPECT_TRUE(pj.contains(key)) << key;
  EXPECT_GT(fs::file_size(path("param.png")), 10000u);
  EXPECT_GT(fs::file_size(path("param.svg")), 10000u);
  std::ifstream saved(path("param.fgproj"));
  const auto project = nlohmann::json::parse(saved);
  EXPECT_EQ(project["parameterization"]["edges"][0]["grid"], 24);

  // compile builds it; evaluate-param measures it.
  const CliRun c = run_cli("compile " + shq(path("param.fgproj")) + " -o " + shq(path("param.fg")) +
                           " --json --quiet");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(c.out)["parameter_spaces"][0]["grid"], 24);
  const CliRun e =
      run_cli("evaluate-param " + shq(path("param.fg")) + " --edge 0 --targets 60 --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_LT(ej["inside"]["mean"].get<double>(), 0.01);
  EXPECT_LT(ej["inside"]["p95"].get<double>(), 0.03);

  // synth: a control and a target; the aimed segment reports both points.
  std::ofstream(path("aim.txt")) << "at 0 control 0.2 0.3\nat 0 target 0.1 0.9 1.2\n";
  const CliRun s = run_cli("synth " + shq(path("param.fg")) + " --seconds 6 --script " +
                           shq(path("aim.txt")) + " -o " + shq(path("aim.bvh")) + " --json");
  ASSERT_EQ(s.status, 0) << s.err;
  const auto sj = nlohmann::json::parse(s.out);
  EXPECT_EQ(sj["nan_frames"], 0);
  bool aimed = false;
  for (const auto& seg : sj["segments"]) {
    EXPECT_TRUE(seg.contains("parameter_joint"));
    aimed = aimed || (seg.contains("target") && seg.contains("expected"));
  }
  EXPECT_TRUE(aimed);
  // Two targets: aimed ahead by default, alone with --no-look-ahead; both
  // aim the first step at the first target.
  std::ofstream(path("path.txt")) << "at 0 target 0.1 0 1.2\nat 0 target 0.3 0 2.4\n";
  for (const char* flag : {"", " --no-look-ahead"}) {
    const CliRun walked =
        run_cli("synth " + shq(path("param.fg")) + " --seconds 4 --script " +
                shq(path("path.txt")) + " -o " + shq(path("path.bvh")) + " --json" + flag);
    ASSERT_EQ(walked.status, 0) << flag << walked.err;
    int targets = 0;
    const auto played = nlohmann::json::parse(walked.out);
    for (const auto& seg : played["segments"]) targets += seg.contains("target") ? 1 : 0;
    EXPECT_EQ(targets, 2) << flag;
  }

  // Errors: an edge that does not exist, a bad control line.
  const CliRun bad = run_cli("evaluate-param " + shq(path("param.fg")) + " --edge nosuch");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("no fat edge 'nosuch'"), std::string::npos) << bad.err;
  std::ofstream(path("bad.txt")) << "at 0 control 3 0\n";
  const CliRun badc = run_cli("synth " + shq(path("param.fg")) + " --script " +
                              shq(path("bad.txt")) + " -o " + shq(path("bad.bvh")));
  EXPECT_NE(badc.status, 0);
  EXPECT_NE(badc.err.find("bad.txt:1"), std::string::npos) << badc.err;
  EXPECT_FALSE(fs::exists(path("bad.bvh")));
}

}  // namespace
}  // namespace fg::test
