// Issue 20 in the viewer: scripts that are no regular file or too large, an
// output over an input, a headless script run that ends, and errors and
// exit codes as the CLI gives them.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fatgraph/runtime/asset_file.h"
#include "runtime_fixtures.h"
#include "viewer_run.h"

namespace fg::viewer {
namespace {

namespace fs = std::filesystem;

#ifdef FATGRAPH_VIEWER

struct ViewerExit {
  int status = -1;
  std::string log;
};

// The viewer without a display: what is checked before the window opens.
// `timeout` turns a hang into status 124.
ViewerExit run_viewer(const std::string& args) {
  const std::string cmd = "timeout 60 '" FATGRAPH_VIEWER "' " + args + " 2>&1 </dev/null";
  ViewerExit r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.log.append(buf.data(), n);
  const int raw = ::pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class ViewerHardening : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fatgraph_viewer_hard_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    static const test::CompiledCorpus walk = test::synthetic_walk_asset();
    ASSERT_TRUE(rt::save_asset((dir_ / "walk.fg").string(), walk.asset));
    std::ofstream(dir_ / "s.txt") << "at 0.2 stick 1 0\nat 0.5 key W\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  void expect_error(const ViewerExit& r, int status, const std::string& needle) {
    EXPECT_EQ(r.status, status) << r.log;
    EXPECT_NE(r.log.find("fatgraph-viewer: error:"), std::string::npos) << r.log;
    EXPECT_NE(r.log.find(needle), std::string::npos) << r.log;
    EXPECT_EQ(std::count(r.log.begin(), r.log.end(), '\n'), 1) << r.log;
  }
  std::string asset() const { return q(dir_ / "walk.fg"); }
  fs::path dir_;
};

// Rows 1 and 2: /dev/zero, a FIFO, a folder and a huge file are refused
// before anything is read (they crashed with bad_alloc, hung, or ran empty).
TEST_F(ViewerHardening, ScriptsMustBeSmallRegularFiles) {
  expect_error(run_viewer(asset() + " --script /dev/zero --frames 10"), 1, "not a regular file");
  ASSERT_EQ(::mkfifo((dir_ / "f.txt").c_str(), 0600), 0);
  expect_error(run_viewer(asset() + " --script " + q(dir_ / "f.txt") + " --frames 10"), 1,
               "not a regular file");
  fs::create_directories(dir_ / "folder");
  expect_error(run_viewer(asset() + " --script " + q(dir_ / "folder") + " --frames 10"), 1,
               "folder");
  std::ofstream(dir_ / "big.txt").close();
  fs::resize_file(dir_ / "big.txt", 100u << 20);
  expect_error(run_viewer(asset() + " --script " + q(dir_ / "big.txt") + " --frames 10"), 1,
               "too large");
}

// Row 4: --report, --screenshot and a script's screenshot onto an input.
TEST_F(ViewerHardening, NoOutputOverAnInput) {
  const std::string before = read_all(dir_ / "walk.fg");
  fs::create_symlink(dir_ / "walk.fg", dir_ / "link.fg");
  expect_error(run_viewer(asset() + " --frames 3 --report " + q(dir_ / "walk.fg")), 2,
               "is the input");
  expect_error(run_viewer(asset() + " --frames 3 --screenshot " + q(dir_ / "link.fg")), 2,
               "is the input");
  expect_error(run_viewer(asset() + " --script " + q(dir_ / "s.txt") + " --frames 3 --report " +
                          q(dir_ / "s.txt")),
               2, "is the input");
  std::ofstream(dir_ / "shot.txt") << "at 0 screenshot " << (dir_ / "walk.fg").string() << "\n";
  expect_error(run_viewer(asset() + " --script " + q(dir_ / "shot.txt") + " --frames 3"), 2,
               "shot.txt:1:");
  EXPECT_EQ(read_all(dir_ / "walk.fg"), before);
}

// Row 14: an unknown action is refused as synth refuses it; usage errors
// exit 2 as fatgraph's do (CLI11's own code was 105).
TEST_F(ViewerHardening, ScriptActionsAndUsageErrorsAreCheckedAsTheCliChecksThem) {
  std::ofstream(dir_ / "act.txt") << "at 0 stick 1 0\nat 30 action nosuch\n";
  expect_error(run_viewer(asset() + " --script " + q(dir_ / "act.txt") + " --frames 3"), 1,
               "act.txt:2: no fat edge named 'nosuch'");
  EXPECT_EQ(run_viewer(asset() + " --frames 0").status, 2);
  EXPECT_EQ(run_viewer(asset() + " --no-such-option").status, 2);
  EXPECT_EQ(run_viewer(asset() + " --help").status, 0);
  EXPECT_NE(run_viewer("--help").log.find("script's last event"), std::string::npos);
}

#ifndef FATGRAPH_SANITIZED
// Row 7: with --script and no --frames the run ends with the script's last
// event, then takes the screenshot and writes the report.
TEST_F(ViewerHardening, HeadlessScriptRunWithoutFramesEnds) {
  if (!test::have_xvfb_run()) GTEST_SKIP() << "xvfb-run is not installed";
  const test::ViewerRun run =
      test::run_viewer_under_xvfb((dir_ / "walk.fg").string(),
                                  "--script " + q(dir_ / "s.txt") + " --screenshot " +
                                      q(dir_ / "n.png") + " --report " + q(dir_ / "r.json"),
                                  dir_ / "log.txt");
  if (run.no_opengl()) GTEST_SKIP() << "no OpenGL 3.3 under xvfb here: " << run.log;
  ASSERT_EQ(run.status, 0) << run.log;
  EXPECT_GT(fs::file_size(dir_ / "n.png"), 1000u);
  std::ifstream rf(dir_ / "r.json");
  const auto report = nlohmann::json::parse(rf);
  // The event at 0.5 s plays on frame 30 (1/60 s steps): 31 frames drawn.
  EXPECT_EQ(report["frames"], 31);
}

// Row 14: a scripted screenshot that cannot be written fails the run with
// the viewer's prefix (it printed an unprefixed line and exited 0).
TEST_F(ViewerHardening, AFailedScriptedScreenshotFailsTheRun) {
  if (!test::have_xvfb_run()) GTEST_SKIP() << "xvfb-run is not installed";
  std::ofstream(dir_ / "full.txt") << "at 0.1 screenshot /dev/full\n";
  const test::ViewerRun run = test::run_viewer_under_xvfb(
      (dir_ / "walk.fg").string(), "--script " + q(dir_ / "full.txt") + " --frames 10",
      dir_ / "log.txt");
  if (run.no_opengl()) GTEST_SKIP() << "no OpenGL 3.3 under xvfb here: " << run.log;
  EXPECT_NE(run.status, 0) << run.log;
  EXPECT_NE(run.log.find("fatgraph-viewer: error: /dev/full"), std::string::npos) << run.log;
}
#endif

#endif

}  // namespace
}  // namespace fg::viewer
