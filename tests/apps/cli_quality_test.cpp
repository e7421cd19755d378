// `fatgraph bench quality` as a user runs it: usage errors, a corpus that
// cannot be built reported as such, and the figures it measures on a real
// walking corpus, held to issue 17's targets.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "test_paths.h"

namespace fg {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shq;

fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("fatgraph_quality_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(CliQuality, RefusesBadOptions) {
  for (const std::string bad : {"--seeds 0", "--seconds nan", "--seconds 0", "--frobnicate"}) {
    const auto r = run_cli("bench quality " + bad);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_FALSE(r.err.empty()) << bad;  // one line saying what was wrong
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST(CliQuality, ACorpusThatCannotBeBuiltIsAFailedRowAndExitOne) {
  const fs::path out = scratch("missing");
  const auto r =
      run_cli("bench quality /nonexistent/corpus --json --quiet --out " + shq(out.string()));
  EXPECT_EQ(r.status, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["corpora"].size(), 1u);
  EXPECT_FALSE(j["corpora"][0]["ok"].get<bool>());
  EXPECT_NE(j["corpora"][0]["error"].get<std::string>().find("/nonexistent/corpus"),
            std::string::npos)
      << j.dump();
  fs::remove_all(out);
}

TEST(CliQuality, TheWalkOfCmu144PlaysWithinItsMembersAndReachesItsTargets) {
  FG_REQUIRE_MOCAP();
  const fs::path out = scratch("walk");
  const std::string corpus = test::mocap_dir() + "/walk/cmu_cgspeed";
  const auto r = run_cli("bench quality " + shq(corpus) +
                         " --seconds 20 --seeds 1 --json --quiet --out " + shq(out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["corpora"].size(), 1u);
  const auto& c = j["corpora"][0];
  ASSERT_TRUE(c["ok"].get<bool>()) << c.dump();
  // One hub, one fat edge of walk cycles, its members one tempo.
  EXPECT_EQ(c["hubs"].get<int>(), 1);
  EXPECT_GE(c["fat_edges"][0]["members"].get<int>(), 20);
  EXPECT_LE(c["fat_edges"][0]["length_ratio"].get<double>(), 1.5);
  // Every played step lasts as long as its members (within 10%).
  const auto& s = c["synthesis"];
  EXPECT_GE(s["share_within_bounds"].get<double>(), 0.99) << s.dump();
  // Root speed within 10% of the takes' mean.
  const double speed =
      s["root_speed_mean"].get<double>() / c["takes"]["root_speed_mean"].get<double>();
  EXPECT_GT(speed, 0.9);
  EXPECT_LT(speed, 1.1);
  // Planted feet: with locking (the default) under the takes' skating, and
  // far under it switched off; the knee never steps more than the takes'
  // p99.9, nor any joint more than the takes' largest step.
  const auto& takes = c["takes"];
  EXPECT_LE(s["foot_skating"].get<double>(), 1.0 * takes["foot_skating"].get<double>()) << s.dump();
  EXPECT_LE(s["foot_skating"].get<double>(),
            0.6 * s["foot_skating_locking_switched"].get<double>());
  EXPECT_LE(s["knee_step_max"].get<double>(), takes["knee_step_p999"].get<double>()) << s.dump();
  EXPECT_GE(takes["knee_step_max"].get<double>(), takes["knee_step_p999"].get<double>());
  EXPECT_LE(s["rotation_step_max"].get<double>(), takes["rotation_step_max"].get<double>());
  // Targets on the written BVH: within 3% of the height on average, and the
  // run time's prediction within 1%.
  const auto& t = c["targets"];
  ASSERT_TRUE(t["measured"].get<bool>()) << t.dump();
  EXPECT_GE(t["count"].get<int>(), 10);
  EXPECT_LT(t["target_mean"].get<double>(), 0.03) << t.dump();
  EXPECT_LT(t["prediction_mean"].get<double>(), 0.01) << t.dump();
  // The same circle turning right: reached as well.
  const auto& right = c["targets_right"];
  ASSERT_TRUE(right["measured"].get<bool>()) << right.dump();
  EXPECT_GE(right["count"].get<int>(), 10);
  EXPECT_LT(right["target_mean"].get<double>(), 0.03) << right.dump();
  EXPECT_LT(right["prediction_mean"].get<double>(), 0.01) << right.dump();
  EXPECT_GT(c["cost"]["ratio_to_baseline"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(out / "walk_cmu_cgspeed_root_speed.png"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace fg
