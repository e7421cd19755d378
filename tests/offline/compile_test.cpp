// The compiler and offline synthesis: graph pruning, and motion played from
// compiled real capture measured against its sources.
#include "fatgraph/offline/compile.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fatgraph/offline/motion_quality.h"
#include "fatgraph/offline/synthesize.h"
#include "runtime_fixtures.h"
#include "static_root_bvh.h"
#include "test_import.h"
#include "test_paths.h"

namespace fg {
namespace {

TEST(StronglyConnected, FindsComponentsOfSmallGraphs) {
  // 0 <-> 1, 1 -> 2, 2 -> 3 -> 2, 4 alone.
  const auto c = strongly_connected_components(5, {{0, 1}, {1, 0}, {1, 2}, {2, 3}, {3, 2}});
  EXPECT_EQ(c[0], c[1]);
  EXPECT_EQ(c[2], c[3]);
  EXPECT_NE(c[0], c[2]);
  EXPECT_NE(c[4], c[0]);
  EXPECT_NE(c[4], c[2]);
}

TEST(Compile, DropsHubsACharacterCouldNotLeave) {
  test::CompiledCorpus c = test::synthetic_walk_asset();
  ASSERT_EQ(c.project.graph.hubs.size(), 1u);
  // A second hub reached from the first by one edge, with nothing leaving it.
  FatGraph& g = c.project.graph;
  const Edge& first = g.edges[0];
  Hub dead;
  dead.base = first.end - 1;
  dead.matches = {first.end - 1};
  g.hubs.push_back(dead);
  g.edges.push_back({first.clip, first.first, first.end, 0, 1});
  g.fat_edges.push_back({0, 1, {static_cast<int>(g.edges.size()) - 1}, "into_the_void"});
  std::vector<const Motion*> p;
  for (const Motion& m : c.clips) p.push_back(&m);
  auto features = PoseFeatures::build(p);
  ASSERT_TRUE(features);
  CompileReport report;
  auto asset = compile_project(c.project, c.clips, *features, {}, &report);
  ASSERT_TRUE(asset) << asset.error().to_string();
  EXPECT_EQ(asset->hubs().size(), 1u);
  EXPECT_EQ(asset->fat_edges().size(), 1u);
  EXPECT_EQ(report.hubs_dropped, 1);
  EXPECT_EQ(report.fat_edges_dropped, 1);
  EXPECT_EQ(report.segments_dropped, 1);
  EXPECT_EQ(report.fat_edge_index.back(), -1);
  EXPECT_EQ(report.hub_index[1], -1);

  // Only the dead end left: nothing a character could play forever.
  g.fat_edges.erase(g.fat_edges.begin());
  auto none = compile_project(c.project, c.clips, *features);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("cannot leave"), std::string::npos);
}

// A clip without a joint of the character's main chain cannot be mapped
// onto it: refused, naming the clip and the joint.
TEST(Compile, RefusesClipsOfAnotherSkeleton) {
  test::CompiledCorpus c = test::synthetic_walk_asset();
  ASSERT_EQ(c.clips[1].skeleton.names[3], "Neck");
  c.clips[1].skeleton.names[3] += "_renamed";
  std::vector<const Motion*> p;
  for (const Motion& m : c.clips) p.push_back(&m);
  auto features = PoseFeatures::build(p);
  ASSERT_TRUE(features);
  auto asset = compile_project(c.project, c.clips, *features);
  ASSERT_FALSE(asset);
  EXPECT_EQ(asset.error().file, "walk_12.bvh");
  EXPECT_NE(asset.error().message.find("lacks joint 'Neck' of the character's main chain"),
            std::string::npos)
      << asset.error().message;
}

TEST(Compile, OtherRatesResampleSegmentsAndTimeMaps) {
  test::CompiledCorpus c = test::synthetic_walk_asset();
  std::vector<const Motion*> p;
  for (const Motion& m : c.clips) p.push_back(&m);
  auto features = PoseFeatures::build(p);
  ASSERT_TRUE(features);
  CompileOptions o;
  o.fps = 60.0;
  auto fast = compile_project(c.project, c.clips, *features, o);
  ASSERT_TRUE(fast) << fast.error().to_string();
  EXPECT_EQ(fast->fps(), 60.0);
  // About twice the frames per segment.
  const double ratio = double(fast->frame_count()) / double(c.asset.frame_count());
  EXPECT_NEAR(ratio, 2.0, 0.05);
}

TEST(Synthesize, ScriptsParseAndBadLinesAreNamed) {
  auto ok = parse_script(
      "# a comment\nat 2 action walk\n\nat 0.5 weights 1 0 2 # inline\nat 1 random-weights\n",
      "s.txt");
  ASSERT_TRUE(ok) << ok.error().to_string();
  ASSERT_EQ(ok->size(), 3u);
  EXPECT_EQ((*ok)[0].kind, ScriptEvent::Kind::kWeights);  // sorted by time
  EXPECT_EQ((*ok)[0].weights, (std::vector<float>{1.0f, 0.0f, 2.0f}));
  EXPECT_EQ((*ok)[2].action, "walk");
  for (const char* bad :
       {"at x action a", "at -1 action a", "after 1 action a", "at 1 jump", "at 1 weights",
        "at 1 weights 1 nan", "at 1 action", "at 1 random-weights 3", "at 1e300 action a"}) {
    auto r = parse_script(std::string("# first\n") + bad + "\n", "s.txt");
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().line, 2) << bad;
    EXPECT_EQ(r.error().file, "s.txt");
  }
}

TEST(Synthesize, ScriptErrorsNameTheLine) {
  const test::CompiledCorpus c = test::synthetic_walk_asset();
  auto events = parse_script("at 0 action nowhere\n", "s.txt");
  ASSERT_TRUE(events);
  auto r = synthesize(c.asset, *events, {}, "s.txt");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().line, 1);
  events = parse_script("\nat 1 weights 1 2 3\n", "s.txt");
  ASSERT_TRUE(events);
  r = synthesize(c.asset, *events, {}, "s.txt");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().line, 2);
  EXPECT_NE(r.error().message.find("members"), std::string::npos);
}

// A file whose root sits still above the hips compiles to the asset of the
// file without it: the compiler plays on the body root.
TEST(Compile, StaticRootAboveTheHipsGivesTheSameAsset) {
  FG_REQUIRE_MOCAP();
  const std::string file = test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh";
  auto original = import_motion(file, test::import_at_fps(30.0));
  ASSERT_TRUE(original) << original.error().to_string();
  // Shifted along the floor and turned 30 degrees about the vertical.
  auto wrapped = test::import_with_static_root(file, "40 0 -25 0 0 30", test::import_at_fps(30.0));
  ASSERT_TRUE(wrapped) << wrapped.error().to_string();
  ASSERT_EQ(wrapped->motion.joint_count(), original->motion.joint_count() + 1);
  const test::CompiledCorpus a = test::compile_clips({original->motion}, {file});
  const test::CompiledCorpus b = test::compile_clips({wrapped->motion}, {file});
  EXPECT_EQ(b.asset.skeleton().names, a.asset.skeleton().names);
  ASSERT_EQ(b.asset.fat_edges().size(), a.asset.fat_edges().size());
  ASSERT_EQ(b.asset.frame_count(), a.asset.frame_count());
  ASSERT_EQ(b.asset.rotations().size(), a.asset.rotations().size());
  double worst_root = 0.0, worst_rotation = 0.0;
  for (int f = 0; f < a.asset.frame_count(); ++f) {
    const rt::RootSample& p = a.asset.roots()[static_cast<std::size_t>(f)];
    const rt::RootSample& q = b.asset.roots()[static_cast<std::size_t>(f)];
    worst_root = std::max({worst_root, double(std::fabs(p.x - q.x)), double(std::fabs(p.z - q.z)),
                           double(std::fabs(p.heading - q.heading)),
                           double(std::fabs(p.height - q.height))});
    for (int j = 0; j < a.asset.joint_count(); ++j)
      worst_rotation =
          std::max(worst_rotation,
                   1.0 - std::fabs(double(dot(a.asset.rotation(f, j), b.asset.rotation(f, j)))));
  }
  EXPECT_LT(worst_root, 1e-4);
  EXPECT_LT(worst_rotation, 1e-6);
}

// Headings face where a walk goes: CMU 16's straight walk (16_21) ends
// along +Z of its segments' start frames, its veers turn the way they are
// named, and the run time then aims steps where they land. With each
// frame's own facing from the legs' line the straight walk went 21° to the
// side (0.62 m of 1.71 m), 18° with the facing smoothed alone.
TEST(Compile, HeadingsFaceWhereTheWalkGoes) {
  FG_REQUIRE_MOCAP();
  std::vector<Motion> clips;
  std::vector<std::string> names;
  for (const std::string& file :
       test::files_with_extension(test::mocap_dir() + "/walk/cmu16_snu_retarget", ".bvh")) {
    auto m = import_motion(file, test::import_at_fps(30.0));
    ASSERT_TRUE(m) << m.error().to_string();
    clips.push_back(m->motion);
    names.push_back(file);
  }
  ASSERT_EQ(clips.size(), 5u);
  const test::CompiledCorpus c = test::compile_clips(std::move(clips), std::move(names));
  const rt::Asset& a = c.asset;
  int straight = 0;
  double left_turn = 0.0, right_turn = 0.0;
  for (const rt::Segment& s : a.segments()) {
    const rt::RootSample& end =
        a.roots()[static_cast<std::size_t>(s.first_frame + s.frame_count - 1)];
    const std::string& clip = a.clip_names()[static_cast<std::size_t>(s.clip)];
    const double deg = 180.0 / 3.14159265358979;
    if (clip == "16_21_1" && std::hypot(end.x, end.z) > 1.0) {
      ++straight;
      EXPECT_LT(std::fabs(std::atan2(end.x, end.z)) * deg, 4.0) << end.x << " " << end.z;
      EXPECT_LT(std::fabs(end.heading) * deg, 4.0);
    }
    if (clip == "16_24_1") left_turn = std::max(left_turn, double(end.heading) * deg);
    if (clip == "16_26_1") right_turn = std::min(right_turn, double(end.heading) * deg);
  }
  EXPECT_GE(straight, 2);
  EXPECT_GT(left_turn, 10.0);    // "veer left": +X is the character's left
  EXPECT_LT(right_turn, -10.0);  // "veer right"
}

// The walking figure: a 60 s walk with weights changing at every
// hub has no NaN, no pop (largest frame-to-frame rotation change within the
// sources' own largest) and foot skating within 1.5x the sources'.
TEST(Synthesize, RealWalkOfSixtySecondsIsCleanSmoothAndGrounded) {
  FG_REQUIRE_MOCAP();
  const std::string file = test::mocap_dir() + "/walk/cmu_cgspeed/144_03.bvh";
  auto m = import_motion(file, test::import_at_fps(30.0));
  ASSERT_TRUE(m) << m.error().to_string();
  std::vector<Motion> clips{m->motion};
  const test::CompiledCorpus c = test::compile_clips(clips, {file});
  ASSERT_EQ(c.asset.fat_edges().size(), 1u);
  SynthesisOptions o;
  o.seconds = 60.0;
  o.seed = 5;
  auto s = synthesize(c.asset, {}, o);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->nan_frames, 0);
  EXPECT_GE(s->edges.size(), 40u);
  int mixed = 0;
  for (const PlayedEdge& e : s->edges) mixed += e.nonzero_weights > 1 ? 1 : 0;
  EXPECT_GE(mixed, 20);  // most segments really blend
  const MotionQuality synth = measure_quality(s->motion);
  const MotionQuality source = measure_quality(m->motion);
  std::printf(
      "60 s walk: foot skating %.4f vs source %.4f heights/s (%.2fx); largest rotation step %.3f "
      "vs %.3f rad\n",
      synth.foot_skating, source.foot_skating, synth.foot_skating / source.foot_skating,
      synth.max_rotation_step, source.max_rotation_step);
  EXPECT_EQ(synth.nan_values, 0);
  EXPECT_LE(synth.max_rotation_step, source.max_rotation_step);
  EXPECT_LE(synth.foot_skating, 1.5 * source.foot_skating);
  EXPECT_GT(synth.root_speed_mean, 0.5 * source.root_speed_mean);  // it walks
}

// The tennis figure: queued swings and waits are played in order,
// each from a hub.
TEST(Synthesize, RealTennisPlaysQueuedSwingsAndWaitsInOrder) {
  FG_REQUIRE_MOCAP();
  std::vector<Motion> clips;
  std::vector<std::string> names;
  for (const std::string& f :
       test::files_with_extension(test::mocap_dir() + "/batting/snu_tennis", ".bvh")) {
    auto m = import_motion(f, test::import_at_fps(30.0));
    ASSERT_TRUE(m) << m.error().to_string();
    clips.push_back(std::move(m->motion));
    names.push_back(f);
  }
  const test::CompiledCorpus c = test::compile_clips(std::move(clips), std::move(names));
  const rt::Asset& a = c.asset;
  // Fat edge 0 is the swing group, 1 the short wait (docs/graph.md).
  ASSERT_GE(a.fat_edges().size(), 3u);
  ASSERT_EQ(a.fat_edges()[0].from_hub, a.fat_edges()[1].from_hub);
  const std::vector<int> wanted{1, 0, 1, 1, 2, 1};
  std::string script;
  for (std::size_t i = 0; i < wanted.size(); ++i)
    script += "at " + std::to_string(0.5 + 6.0 * double(i)) + " action " +
              std::to_string(wanted[i]) + "\n";
  auto events = parse_script(script, "tennis.txt");
  ASSERT_TRUE(events);
  SynthesisOptions o;
  o.seconds = 6.0 * double(wanted.size()) + 6.0;
  auto s = synthesize(a, *events, o);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->nan_frames, 0);
  // Each request is played: the first edge started after its time is it.
  std::size_t next = 0;
  for (std::size_t i = 0; i < wanted.size(); ++i) {
    const double t = 0.5 + 6.0 * double(i);
    while (next < s->edges.size() && s->edges[next].start < t) ++next;
    ASSERT_LT(next, s->edges.size()) << "request " << i << " never played";
    EXPECT_EQ(s->edges[next].fat_edge, wanted[i]) << "request " << i << " at " << t << " s";
    // Every edge starts at a hub: the one the previous edge ended at.
    if (next > 0) {
      EXPECT_EQ(a.fat_edges()[static_cast<std::size_t>(s->edges[next].fat_edge)].from_hub,
                a.fat_edges()[static_cast<std::size_t>(s->edges[next - 1].fat_edge)].to_hub);
    }
  }
}

}  // namespace
}  // namespace fg
