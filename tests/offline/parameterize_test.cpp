// Parameter spaces (DESIGN.md step 7): the automatic choices, precision of
// the grid on real and synthetic walks, world targets followed by a
// synthesized walk (measured on the written BVH), a control sweep, and the
// project settings.
#include "fatgraph/offline/parameterize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/motion_quality.h"
#include "fatgraph/offline/parameter_settings.h"
#include "fatgraph/offline/random.h"
#include "fatgraph/offline/synthesize.h"
#include "parameter_settings_json.h"  // src/offline
#include "runtime_fixtures.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

test::CompiledCorpus real_walk() {
  const std::string file = test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh";
  auto m = import_motion(file, test::import_at_fps(30.0));
  EXPECT_TRUE(m) << m.error().to_string();
  return test::compile_clips({m->motion}, {file});
}

void print_stats(const char* what, const ParameterEvaluation& r) {
  std::printf(
      "%s: blended targets %d mean %.3f%% p95 %.3f%%; inside %d targets mean %.3f%% p95 %.3f%% "
      "max %.3f%% of height; outside %d targets "
      "(%.1f%% beyond) aimed point reached within mean %.3f%% p95 %.3f%%; %d reachable grid "
      "points\n",
      what, r.blended.count, 100 * r.blended.mean, 100 * r.blended.p95, r.inside.count,
      100 * r.inside.mean, 100 * r.inside.p95, 100 * r.inside.max, r.outside_to_target.count,
      100 * r.outside_distance_mean, 100 * r.outside_to_clamped.mean,
      100 * r.outside_to_clamped.p95, r.reachable_grid_points);
}

TEST(Parameterize, SyntheticWalkIsLocomotionOnAFlatPlaneAndReachesTargets) {
  const test::CompiledCorpus c = test::synthetic_walk_asset();
  ASSERT_EQ(c.asset.fat_edges().size(), 1u);
  const rt::ParameterSpace* s = rt::find_parameter_space(c.asset, 0);
  ASSERT_NE(s, nullptr) << "compile builds the space by default";
  EXPECT_EQ(s->joint, 0);  // the root, at the end of the edge
  EXPECT_FLOAT_EQ(s->time, static_cast<float>(c.asset.reference_segment(0).frame_count - 1));
  EXPECT_GT(std::fabs(s->normal.y), 0.95f);  // step ends lie on the floor plane
  EXPECT_GT(s->axis_v.z, 0.95f);             // v is forward
  EXPECT_LT(s->residual / c.asset.height(), 0.01f);
  auto r = evaluate_parameterization(c.asset, 0, 150);
  ASSERT_TRUE(r) << r.error().to_string();
  print_stats("synthetic walk", *r);
  EXPECT_GE(r->inside.count, 150);
  EXPECT_LT(r->inside.mean, 0.01);
  EXPECT_LT(r->inside.p95, 0.03);
  // Outside, the aimed point is what the joint reaches.
  EXPECT_LT(r->outside_to_clamped.mean, 0.01);
}

// Beyond the paper: extrapolation (off by default) adds grid points that
// only weights below zero reach, and the run time plays them cleanly.
TEST(Parameterize, ExtrapolationReachesFurtherAndPlaysCleanly) {
  const test::CompiledCorpus c = test::synthetic_walk_asset();
  ParameterizeOptions o;
  o.extrapolate = true;
  auto p = parameterize_edge(c.asset, 0, o);
  ASSERT_TRUE(p) << p.error().to_string();
  int extrapolated = 0, negative = 0;
  for (const rt::GridPoint& gp : p->grid_points) extrapolated += gp.kind == 2;
  for (const rt::GridEntry& e : p->grid_entries) {
    negative += e.weight < 0.0f;
    EXPECT_GE(e.weight, -o.extrapolation_bound - 0.02);
  }
  EXPECT_GT(extrapolated, 0);
  EXPECT_GT(negative, 0);
  const auto plain = evaluate_parameterization(c.asset, 0, 150);
  auto a = with_parameterization(c.asset, *p, "extrapolated");
  ASSERT_TRUE(a) << a.error().to_string();
  auto r = evaluate_parameterization(*a, 0, 150);
  ASSERT_TRUE(r && plain);
  print_stats("synthetic walk, extrapolated", *r);
  std::printf(
      "extrapolated cells: %d targets, mean %.3f%% p95 %.3f%%; outside targets %.1f%% "
      "from the region (%.1f%% without extrapolation)\n",
      r->extrapolated.count, 100 * r->extrapolated.mean, 100 * r->extrapolated.p95,
      100 * r->outside_distance_mean, 100 * plain->outside_distance_mean);
  EXPECT_GT(r->extrapolated.count, 0);
  EXPECT_LT(r->extrapolated.mean, 0.01);
  EXPECT_LT(r->extrapolated.p95, 0.03);
  EXPECT_LT(r->outside_distance_mean, plain->outside_distance_mean);
  // The control over every grid point, extrapolated ones included.
  std::vector<ScriptEvent> script;
  for (int k = 0; k <= 40; ++k) {
    ScriptEvent e;
    e.time = 0.5 * k;
    e.kind = ScriptEvent::Kind::kControl;
    e.weights = {-1.0f + 0.05f * static_cast<float>(k), k % 2 ? 1.0f : -1.0f};
    script.push_back(e);
  }
  SynthesisOptions so;
  so.seconds = 21.0;
  auto s = synthesize(*a, script, so);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->nan_frames, 0);
  const MotionQuality q = measure_quality(s->motion);
  EXPECT_EQ(q.nan_values, 0);
  EXPECT_GT(q.root_speed_mean, 0.1);  // it walks on
}

TEST(Parameterize, RefusesWhatCannotBeParameterized) {
  const test::CompiledCorpus c = test::synthetic_walk_asset();
  ParameterizeOptions o;
  EXPECT_FALSE(parameterize_edge(c.asset, 5, o));
  o.time = 1e6;
  EXPECT_FALSE(parameterize_edge(c.asset, 0, o));
  o = {};
  o.grid = 1;
  EXPECT_FALSE(parameterize_edge(c.asset, 0, o));
  o = {};
  o.joint = 999;
  EXPECT_FALSE(parameterize_edge(c.asset, 0, o));
}

TEST(Parameterize, ChosenJointAndTimeAreKeptAndDeterministic) {
  const test::CompiledCorpus c = test::synthetic_walk_asset();
  ParameterizeOptions o;
  o.joint = 3;
  o.time = 10.0;
  o.samples = 120;
  o.grid = 12;
  auto a = parameterize_edge(c.asset, 0, o);
  auto b = parameterize_edge(c.asset, 0, o);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->space.joint, 3);
  EXPECT_FLOAT_EQ(a->space.time, 10.0f);
  ASSERT_EQ(a->grid_entries.size(), b->grid_entries.size());
  for (std::size_t k = 0; k < a->grid_entries.size(); ++k)
    EXPECT_EQ(a->grid_entries[k].weight, b->grid_entries[k].weight);
  auto copy = with_parameterization(c.asset, *a, "installed");
  ASSERT_TRUE(copy) << copy.error().to_string();
  EXPECT_EQ(copy->parameter_spaces().size(), 1u);  // replaced, not added
  EXPECT_EQ(rt::find_parameter_space(*copy, 0)->joint, 3);
}

TEST(Parameterize, RealWalkReachesTargetsWithinOnePercentOfHeight) {
  FG_REQUIRE_MOCAP();
  const test::CompiledCorpus c = real_walk();
  const rt::ParameterSpace* s = rt::find_parameter_space(c.asset, 0);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->joint, 0);
  auto r = evaluate_parameterization(c.asset, 0, 300);
  ASSERT_TRUE(r) << r.error().to_string();
  print_stats("CMU 144_03 walk", *r);
  EXPECT_GE(r->inside.count, 300);
  EXPECT_LT(r->inside.mean, 0.01);
  EXPECT_LT(r->inside.p95, 0.03);
  EXPECT_LT(r->blended.mean, 0.01);
  EXPECT_LT(r->blended.p95, 0.03);
}

// The issue's kick and swing figures: the automatically chosen joint (a
// foot, a hand) at the time the members spread most, on the largest edges
// of CMU's kicking clips and of SNU's tennis.
TEST(Parameterize, RealKickAndSwingEdgesReachTargetsWithinOnePercentOfHeight) {
  FG_REQUIRE_MOCAP();
  struct Corpus {
    const char* name;
    std::string folder;
    int edges;  // the largest ones
  };
  for (const Corpus& corpus : {Corpus{"CMU kicks", "/kicks/cmu_cgspeed", 1},
                               Corpus{"SNU tennis", "/batting/snu_tennis", 3}}) {
    SCOPED_TRACE(corpus.name);
    std::vector<Motion> clips;
    std::vector<std::string> names;
    for (const std::string& f :
         test::files_with_extension(test::mocap_dir() + corpus.folder, ".bvh")) {
      auto m = import_motion(f, test::import_at_fps(30.0));
      ASSERT_TRUE(m) << m.error().to_string();
      clips.push_back(m->motion);
      names.push_back(f);
    }
    const test::CompiledCorpus c = test::compile_clips(std::move(clips), names);
    for (int k = 0; k < corpus.edges; ++k) {
      const rt::ParameterSpace* s = rt::find_parameter_space(c.asset, k);
      ASSERT_NE(s, nullptr) << k;
      auto r = evaluate_parameterization(c.asset, k, 200);
      ASSERT_TRUE(r) << r.error().to_string();
      const std::string what = std::string(corpus.name) + " edge " + std::to_string(k) + " (" +
                               c.asset.skeleton().names[static_cast<std::size_t>(s->joint)] + ")";
      print_stats(what.c_str(), *r);
      EXPECT_GE(r->inside.count, 200) << k;
      EXPECT_LT(r->inside.mean, 0.01) << k;
      EXPECT_LT(r->inside.p95, 0.03) << k;
    }
    if (corpus.edges < 3) continue;
    // The swing (edge 1, what the demo queues as one) by the hand, at the
    // time the hand spreads most (the automatic choice takes the toes).
    ParameterizeOptions o;
    o.joint = *c.asset.skeleton().find("RightHand");
    auto p = parameterize_edge(c.asset, 1, o);
    ASSERT_TRUE(p) << p.error().to_string();
    auto hand = with_parameterization(c.asset, *p, "hand");
    ASSERT_TRUE(hand) << hand.error().to_string();
    auto r = evaluate_parameterization(*hand, 1, 200);
    ASSERT_TRUE(r) << r.error().to_string();
    const std::string what = "SNU tennis swing edge 1 (RightHand, frame " +
                             std::to_string(static_cast<int>(p->space.time)) + ")";
    print_stats(what.c_str(), *r);
    EXPECT_LT(r->inside.mean, 0.01);
    EXPECT_LT(r->inside.p95, 0.03);
  }
}

// The root's world position at time t of a motion, by forward kinematics of
// its frames (linear between the two around t).
Vec3 root_at(const Motion& m, double t) {
  const double f = t / m.frame_time;
  const int a = std::clamp(static_cast<int>(std::floor(f)), 0, m.frame_count - 1);
  const int b = std::min(a + 1, m.frame_count - 1);
  std::vector<Transform> g(static_cast<std::size_t>(m.skeleton.joint_count()));
  forward_kinematics(m, a, g);
  const Vec3 pa = g[0].translation;
  forward_kinematics(m, b, g);
  const Vec3 pb = g[0].translation;
  const float u = static_cast<float>(f - a);
  return pa + (pb - pa) * u;
}

TEST(Parameterize, SynthesizedWalkFollowsWorldTargetsMeasuredOnTheWrittenBvh) {
  FG_REQUIRE_MOCAP();
  const test::CompiledCorpus c = real_walk();
  const rt::Asset& a = c.asset;
  const rt::ParameterSpace* s = rt::find_parameter_space(a, 0);
  ASSERT_NE(s, nullptr);
  // Plan the targets as a user steering with a point would: each in the
  // reachable region of the step it aims, seen from where the step before
  // it is expected to end, with the same protocol synthesize() follows.
  constexpr int kSteps = 12;
  std::vector<ScriptEvent> script;
  {
    auto ch = rt::Character::create(a);
    ASSERT_TRUE(ch);
    std::uint64_t rng = 3;
    std::uint64_t seen = ch->edges_started();
    auto pick = [&](Vec3 frame, float heading) {
      for (;;) {
        const float u = static_cast<float>(uniform(rng) * 1.2 - 0.6);
        const float v = static_cast<float>(uniform(rng) * 1.2 - 0.6);
        const rt::PlanePoint p = rt::control_to_plane(*s, u, v);
        if (!rt::is_reachable(a, *s, p)) continue;
        const Vec3 l = rt::plane_to_position(*s, p);
        const float cs = std::cos(heading), sn = std::sin(heading);
        return frame + Vec3{cs * l.x + sn * l.z, l.y, -sn * l.x + cs * l.z};
      }
    };
    std::vector<Vec3> targets{pick(ch->edge_start_position(), ch->edge_start_heading())};
    ASSERT_TRUE(ch->set_target(targets[0], true));
    ch->update(0.0f);
    for (int f = 1; static_cast<int>(targets.size()) < kSteps && f < 100000; ++f) {
      ch->update(static_cast<float>(1.0 / a.fps()));
      if (!ch->has_pending_target()) {
        Vec3 end;
        float heading;
        ch->predicted_edge_end(end, heading);
        targets.push_back(pick(end, heading));
        ASSERT_TRUE(ch->set_target(targets.back()));
      }
      if (ch->edges_started() != seen) seen = ch->edges_started();
    }
    for (const Vec3& t : targets) {
      ScriptEvent e;
      e.kind = ScriptEvent::Kind::kTarget;
      e.weights = {t.x, t.y, t.z};
      script.push_back(e);
    }
  }
  SynthesisOptions o;
  o.seconds = 1.6 * kSteps;
  auto synth = synthesize(a, script, o);
  ASSERT_TRUE(synth) << synth.error().to_string();
  EXPECT_EQ(synth->nan_frames, 0);
  const std::string path = ::testing::TempDir() + "/fatgraph_targets.bvh";
  ASSERT_TRUE(save_bvh(path, synth->motion));
  auto back = read_bvh(path);
  ASSERT_TRUE(back) << back.error().to_string();
  std::filesystem::remove(path);
  // A played edge with a target ends where the next one starts.
  double sum = 0.0, worst = 0.0;
  int measured = 0;
  for (std::size_t k = 0; k + 1 < synth->edges.size(); ++k) {
    const PlayedEdge& e = synth->edges[k];
    if (!e.has_target) continue;
    const Vec3 reached = root_at(*back, synth->edges[k + 1].start);
    // Written in metres (the writer's default unit), read back as written.
    const double d = length(reached - e.target) / a.height();
    sum += d;
    worst = std::max(worst, d);
    ++measured;
  }
  ASSERT_GE(measured, kSteps - 2);
  std::printf(
      "followed %d world targets: root at the step ends within mean %.2f%%, max %.2f%% of height\n",
      measured, 100 * sum / measured, 100 * worst);
  EXPECT_LT(sum / measured, 0.03);
}

TEST(Parameterize, ControlSweepTurnsMonotonicallyWithoutNaNOrPops) {
  FG_REQUIRE_MOCAP();
  const test::CompiledCorpus c = real_walk();
  const rt::Asset& a = c.asset;
  // One step per control, from the same start: the heading change.
  // Over the reachable part of the row of constant v that has the most.
  const rt::ParameterSpace* space = rt::find_parameter_space(a, 0);
  ASSERT_NE(space, nullptr);
  float row = 0.0f;
  int most = -1;
  for (int r = -9; r <= 9; ++r) {
    int n = 0;
    for (int k = 0; k <= 20; ++k)
      n += rt::is_reachable(a, *space,
                            rt::control_to_plane(*space, -1.0f + 0.1f * static_cast<float>(k),
                                                 0.1f * static_cast<float>(r)));
    if (n > most) {
      most = n;
      row = 0.1f * static_cast<float>(r);
    }
  }
  std::vector<float> turns;
  for (int k = 0; k <= 20; ++k) {
    const float u = -1.0f + 0.1f * static_cast<float>(k);
    if (!rt::is_reachable(a, *space, rt::control_to_plane(*space, u, row))) continue;
    auto ch = rt::Character::create(a);
    ASSERT_TRUE(ch);
    ASSERT_TRUE(ch->set_control(u, row));
    for (int f = 0; f < 1000 && ch->edges_started() == 1; ++f) ch->update(1.0f / 30.0f);
    turns.push_back(ch->edge_start_heading());
  }
  ASSERT_GE(turns.size(), 5u);
  std::printf("turn per step over the %zu reachable u of v = %.1f (rad):", turns.size(), row);
  for (float t : turns) std::printf(" %.3f", t);
  std::printf("\n");
  // Turning right (u up) is turning clockwise seen from above: the heading
  // about +Y goes down, never up.
  // Near the reachable region's two ends (the hull's extreme members,
  // blended with smoothed time maps since issue 17) the turn flattens or
  // turns back a little; everywhere else it is monotone within 0.02. The
  // control lands positions, not headings: with headings smoothed over
  // 0.25 s and facing where the walk goes (issue 17), one of the last
  // three controls turns back by 0.26 rad (0.15 before, with each frame's
  // own facing from the legs' line), while the circle of targets is
  // followed within 0.3% of the height instead of 2.6%.
  int monotone = 0;
  for (std::size_t k = 1; k < turns.size(); ++k) {
    EXPECT_LE(turns[k], turns[k - 1] + 0.3f) << k;
    monotone += turns[k] <= turns[k - 1] + 0.02f;
  }
  EXPECT_GE(monotone, static_cast<int>(turns.size()) - 3);
  EXPECT_LT(turns.back(), turns.front() - 0.5f);
  // A synthesized sweep: hard left to hard right, short to long steps.
  std::vector<ScriptEvent> script;
  for (int k = 0; k <= 20; ++k) {
    ScriptEvent e;
    e.time = 1.5 * k;
    e.kind = ScriptEvent::Kind::kControl;
    e.weights = {-1.0f + 0.1f * static_cast<float>(k), k % 2 ? 0.8f : -0.8f};
    script.push_back(e);
  }
  SynthesisOptions o;
  o.seconds = 32.0;
  auto s = synthesize(a, script, o);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->nan_frames, 0);
  const MotionQuality q = measure_quality(s->motion);
  const MotionQuality source = measure_quality(c.clips[0]);
  std::printf("control sweep: largest rotation step %.3f rad vs source %.3f\n", q.max_rotation_step,
              source.max_rotation_step);
  EXPECT_LE(q.max_rotation_step, source.max_rotation_step * 1.05);
}

TEST(ParameterSettings, ReadBackAndBadFieldsNamed) {
  ParameterSettings s;
  s.automatic = false;
  EdgeParameterSettings e;
  e.fat_edge = 1;
  e.joint = "LeftFoot";
  e.time = 12.5;
  e.grid = 16;
  s.edges.push_back(e);
  ParameterSettings back;
  ASSERT_TRUE(parse_parameter_settings(parameter_settings_json(s), 2, back));
  EXPECT_EQ(back, s);
  auto message = [](const char* text, int edges) -> std::string {
    ParameterSettings out;
    const Status st = parse_parameter_settings(nlohmann::json::parse(text), edges, out);
    return st ? std::string() : st.error().message;
  };
  EXPECT_NE(message(R"({"edges":[{"fat_edge":0,"grid":1}]})", 1).find("edges[0].grid"),
            std::string::npos);
  EXPECT_NE(message(R"({"edges":[{"fat_edge":3}]})", 1).find("fat_edge"), std::string::npos);
  EXPECT_NE(message(R"({"colour":1})", 1).find("unknown key"), std::string::npos);
  EXPECT_NE(message(R"({"edges":[{"fat_edge":0},{"fat_edge":0}]})", 1).find("twice"),
            std::string::npos);
}

// validate_parameter_settings on typed values says what the file's reader
// says about the same values written out.
TEST(ParameterSettings, ValidateAgreesWithTheReader) {
  ParameterSettings good;
  good.edges.resize(2);
  good.edges[0].fat_edge = 0;
  good.edges[1].fat_edge = 2;
  good.edges[1].time = 40.0;
  EXPECT_TRUE(validate_parameter_settings(good, 3));
  struct Case {
    const char* what;
    std::function<void(EdgeParameterSettings&)> edit;
    int fat_edges;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"grid", [](EdgeParameterSettings& e) { e.grid = 1; }, 3,
       "parameterization.edges[1].grid: expected 2 to 256"},
      {"samples", [](EdgeParameterSettings& e) { e.samples = 100001; }, 3,
       "parameterization.edges[1].samples: expected 3 to 100000"},
      {"fat edge", [](EdgeParameterSettings& e) { e.fat_edge = 3; }, 3,
       "parameterization.edges[1].fat_edge: expected 0 to 2"},
      {"twice", [](EdgeParameterSettings& e) { e.fat_edge = 0; }, 3,
       "parameterization.edges[1].fat_edge: fat edge 0 is listed twice"},
      {"no fat edge", [](EdgeParameterSettings&) {}, 0,
       "parameterization.edges[0].fat_edge: the project has no fat edge"},
      {"time", [](EdgeParameterSettings& e) { e.time = 2e7; }, 3,
       "parameterization.edges[1].time: expected a reference frame (a number >= 0)"},
      {"bound", [](EdgeParameterSettings& e) { e.extrapolation_bound = 0.0; }, 3,
       "parameterization.edges[1].extrapolation_bound: expected a number in (0, 1]"},
      {"seed", [](EdgeParameterSettings& e) { e.seed = std::numeric_limits<std::uint64_t>::max(); },
       3, "parameterization.edges[1].seed: expected 0 to 9223372036854775807"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    ParameterSettings s = good;
    c.edit(s.edges[1]);
    const Status typed = validate_parameter_settings(s, c.fat_edges);
    ASSERT_FALSE(typed);
    EXPECT_EQ(typed.error().message, c.expected);
    ParameterSettings out;
    const Status read = parse_parameter_settings(parameter_settings_json(s), c.fat_edges, out);
    ASSERT_FALSE(read);
    EXPECT_EQ(read.error().message, c.expected);
  }
}

}  // namespace
}  // namespace fg
