// The viewer's session without a display: what it opens (an asset, a
// project, motion files and folders built on the spot) and the background
// compile that puts an author edit into play.
#include "viewer_session.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "fatgraph/runtime/asset_file.h"

namespace fg::viewer {
namespace {

namespace fs = std::filesystem;

// A folder of three generated walks (and a file that is no motion).
class SessionFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("fg_session_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "walks");
    for (int c = 0; c < 3; ++c) {
      SyntheticWalkOptions o;
      o.steps = 14;
      o.seed = static_cast<std::uint64_t>(c + 21);
      auto walk = generate_synthetic_walk(o);
      ASSERT_TRUE(walk);
      ASSERT_TRUE(save_bvh((dir_ / "walks" / ("walk" + std::to_string(c) + ".bvh")).string(),
                           walk->motion));
    }
    std::ofstream(dir_ / "walks" / "README.txt") << "not motion\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<ViewerSession> open_folder(const std::string& output = {}) {
    SessionInputs in;
    in.files = {(dir_ / "walks").string()};
    in.project_output = output;
    auto s = ViewerSession::open(in);
    EXPECT_TRUE(s) << s.error().to_string();
    return s ? std::move(*s) : nullptr;
  }

  fs::path dir_;
};

TEST_F(SessionFolder, AFolderOfMotionFilesIsBuiltCompiledAndPlayed) {
  auto s = open_folder();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->built_from().size(), 3u);  // the README is no motion file
  ASSERT_NE(s->author(), nullptr);
  EXPECT_EQ(s->author()->project().clips.size(), 3u);
  // The walk: one hub and one fat edge of every cycle, as `fatgraph build`.
  EXPECT_EQ(s->asset().hubs().size(), 1u);
  ASSERT_EQ(s->asset().fat_edges().size(), 1u);
  EXPECT_GE(s->asset().fat_edges()[0].member_count, 15);
  const Vec3 start = s->play().character().root().translation;
  for (int f = 0; f < 120; ++f) s->play().update(1.0f / 60.0f);
  const Vec3 now = s->play().character().root().translation;
  EXPECT_GT(std::hypot(now.x - start.x, now.z - start.z), 1.0f);
  // Nothing edited: nothing to compile.
  s->recompile_if_edited();
  EXPECT_FALSE(s->compiling());
  // Without -o the edits have nowhere to go, and saving says so.
  const Status saved = s->author()->save();
  ASSERT_FALSE(saved);
  EXPECT_NE(saved.error().message.find("-o FILE.fgproj"), std::string::npos)
      << saved.error().message;
}

TEST_F(SessionFolder, AnAuthorEditIsCompiledInTheBackgroundAndSwappedIn) {
  const std::string project = (dir_ / "walk.fgproj").string();
  auto s = open_folder(project);
  ASSERT_TRUE(s);
  AuthorModel& author = *s->author();
  ASSERT_EQ(s->asset().hubs().size(), 1u);
  for (int f = 0; f < 90; ++f) s->play().update(1.0f / 60.0f);
  const Vec3 before = s->play().character().root().translation;
  const float heading = s->play().character().heading();
  s->play().set_crowd(5);

  // A second hub half a cycle from the first cuts every cycle in two.
  const std::vector<int>& matches = author.project().graph.hubs[0].matches;
  ASSERT_GE(matches.size(), 3u);
  author.scrub_global((matches[1] + matches[2]) / 2);
  ASSERT_TRUE(author.add_hub(author.clip(), author.frame()));
  EXPECT_EQ(s->asset().hubs().size(), 1u);  // still the old graph
  s->recompile_if_edited();
  EXPECT_TRUE(s->compiling());
  // Play goes on meanwhile, on the old asset.
  s->play().update(1.0f / 60.0f);
  ASSERT_TRUE(s->wait());
  EXPECT_FALSE(s->compiling());
  EXPECT_EQ(s->swaps(), 1);
  EXPECT_EQ(s->compiled_revision(), author.revision());
  ASSERT_EQ(s->asset().hubs().size(), 2u);
  EXPECT_GE(s->asset().fat_edges().size(), 2u);
  EXPECT_NE(s->status().find("2 hub(s)"), std::string::npos) << s->status();
  // The character goes on from where it stood, facing the same way, with
  // its crowd, and plays the new graph.
  const Vec3 after = s->play().character().root().translation;
  EXPECT_LT(std::hypot(after.x - before.x, after.z - before.z), 0.2f);
  EXPECT_NEAR(s->play().character().heading(), heading, 0.2f);
  EXPECT_EQ(s->play().crowd_size(), 5);
  EXPECT_EQ(&s->play().asset(), &s->asset());
  EXPECT_EQ(&s->param().asset(), &s->asset());
  for (int f = 0; f < 240; ++f) s->play().update(1.0f / 60.0f);
  EXPECT_GE(s->play().played().size(), 3u);
  // The same revision is not compiled twice.
  s->recompile_if_edited();
  EXPECT_FALSE(s->compiling());

  // Saved where -o said, and read back with the edit.
  ASSERT_TRUE(author.save()) << author.message();
  auto loaded = load_project(project);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_EQ(loaded->graph.hubs.size(), 2u);
}

TEST_F(SessionFolder, AGraphThatDoesNotCompileKeepsThePreviousAsset) {
  auto s = open_folder();
  ASSERT_TRUE(s);
  AuthorModel& author = *s->author();
  author.select_hub(0);
  ASSERT_TRUE(author.remove_hub());  // no hub: no fat edge to compile
  s->recompile_if_edited();
  EXPECT_FALSE(s->wait());
  EXPECT_EQ(s->swaps(), 0);
  EXPECT_EQ(s->asset().hubs().size(), 1u);
  EXPECT_NE(s->status().find("does not compile"), std::string::npos) << s->status();
  for (int f = 0; f < 60; ++f) s->play().update(1.0f / 60.0f);
  // Not retried until edited again.
  s->recompile_if_edited();
  EXPECT_FALSE(s->compiling());
}

TEST_F(SessionFolder, AssetsProjectsAndBadInputs) {
  auto built = open_folder();
  ASSERT_TRUE(built);
  const std::string asset = (dir_ / "walk.fg").string();
  ASSERT_TRUE(rt::save_asset(asset, built->asset()));
  SessionInputs in;
  in.files = {asset};
  auto played = ViewerSession::open(in);
  ASSERT_TRUE(played) << played.error().to_string();
  EXPECT_EQ((*played)->author(), nullptr);
  EXPECT_EQ((*played)->asset().fat_edges().size(), 1u);
  (*played)->recompile_if_edited();  // no graph to edit
  EXPECT_FALSE((*played)->compiling());

  auto refused = [](const std::vector<std::string>& files, const std::string& says) {
    SessionInputs bad;
    bad.files = files;
    auto s = ViewerSession::open(bad);
    ASSERT_FALSE(s) << says;
    EXPECT_NE(s.error().to_string().find(says), std::string::npos) << s.error().to_string();
  };
  refused({}, "no input");
  refused({asset, (dir_ / "walks").string()}, "opened alone");
  fs::create_directories(dir_ / "empty");
  refused({(dir_ / "empty").string()}, "no motion files");
  refused({(dir_ / "walks" / "README.txt").string()}, "README.txt");
  refused({(dir_ / "absent.fg").string()}, "absent.fg");
}

}  // namespace
}  // namespace fg::viewer
