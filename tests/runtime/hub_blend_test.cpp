// Hub transitions on real corpora: a new edge's blend starts at its
// members' weighted average, not at a power iteration caught half way from
// the old edge's pose (which, on HDM05's kicks, left the kicking foot
// 1.4 rad off and let the next frames catch up at 85 rad/s); and a hub's
// large offsets ease out no harder than the members themselves move.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>
#include <vector>

#include "compiled_folder.h"
#include "fatgraph/offline/build_profile.h"
#include "fatgraph/offline/motion_quality.h"
#include "fatgraph/offline/synthesize.h"
#include "fatgraph/runtime/blend_job.h"
#include "fatgraph/runtime/character.h"
#include "test_paths.h"

namespace fg::rt {
namespace {

// Without inertialization or foot locking the character shows its blend as
// it is. In a frame an edge started in, that is the members' average at
// the edge's start (the dominant eigenvector of Σ wᵢ qᵢ qᵢᵀ, Shin & Oh
// section 5.1, here from Eigen) taken one power step on to the frame's
// time. Joints whose average is nearly ambiguous (second eigenvalue over
// half the first: members up to π apart) are counted, not compared.
TEST(HubBlend, ANewEdgeStartsFromItsMembersAverageWhereTheyDifferWidely) {
  FG_REQUIRE_MOCAP();
  BuildRequest request;
  request.profile = BuildProfile::kKicks;
  auto c = test::build_folder("kicks/hdm05", request);
  ASSERT_TRUE(c) << c.error().to_string();
  const Asset& a = c->asset;
  auto ch = Character::create(a, {.inertialization_halflife = 0.0f, .foot_locking = false});
  ASSERT_TRUE(ch) << ch.error().to_string();
  const auto joints = static_cast<std::size_t>(a.joint_count());
  std::size_t most = 0;
  for (const FatEdge& e : a.fat_edges()) most = std::max(most, std::size_t(e.member_count));
  std::vector<float> scratch(BlendJob::scratch_floats(a, most));
  std::vector<std::int32_t> index_scratch(BlendJob::scratch_indices(most));
  std::vector<std::int32_t> members(most);
  std::vector<float> weights(most);
  std::vector<std::vector<Quat>> member_pose(most, std::vector<Quat>(joints));
  std::vector<Quat> average(joints), expected(joints);
  std::uint64_t rng = 7;
  double worst = 0.0, widest = 0.0;
  int starts = 0;
  long compared = 0, ambiguous = 0;
  for (int f = 0; f < 60 * 30; ++f) {
    const std::uint64_t before = ch->edges_started();
    ch->update(1.0f / 30.0f);
    if (ch->edges_started() == before) continue;
    ++starts;
    const int edge = ch->fat_edge();
    const FatEdge& e = a.fat_edges()[static_cast<std::size_t>(edge)];
    const auto active = ch->active_member_indices();
    float sum = 0.0f;
    for (std::size_t k = 0; k < active.size(); ++k) {
      members[k] = active[k] - e.first_member;
      weights[k] = ch->active_member_weights()[k];
      sum += weights[k];
    }
    BlendJob job{.asset = &a,
                 .fat_edge = edge,
                 .reference_frame = 0.0f,
                 .iterations = 1,
                 .scratch = scratch,
                 .index_scratch = index_scratch};
    // Each member alone at the edge's start: its own pose.
    for (std::size_t k = 0; k < active.size(); ++k) {
      job.members = std::span(members.data() + k, 1);
      job.weights = std::span(weights.data() + k, 1);
      job.rotations = member_pose[k];
      ASSERT_TRUE(job.run());
    }
    std::vector<bool> clear(joints);
    for (std::size_t j = 0; j < joints; ++j) {
      Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
      for (std::size_t k = 0; k < active.size(); ++k) {
        const Quat q = member_pose[k][j];
        const Eigen::Vector4d v(q.w, q.x, q.y, q.z);
        m += (weights[k] / sum) * v * v.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(m);
      const Eigen::Vector4d v = eig.eigenvectors().col(3);
      average[j] = {float(v(0)), float(v(1)), float(v(2)), float(v(3))};
      clear[j] = eig.eigenvalues()(2) <= 0.5 * eig.eigenvalues()(3);
      for (std::size_t k = 0; k < active.size(); ++k)
        widest = std::max(widest, double(angle_between(member_pose[k][j], average[j])));
    }
    // One power step from there to the frame's time, as the character takes.
    job.members = std::span(members.data(), active.size());
    job.weights = std::span(weights.data(), active.size());
    job.reference_frame = ch->reference_frame();
    job.seed = average;
    job.rotations = expected;
    ASSERT_TRUE(job.run());
    const auto shown = ch->local_rotations();
    for (std::size_t j = 1; j < joints; ++j) {  // the root's is turned by the heading
      if (!clear[j]) {
        ++ambiguous;
        continue;
      }
      ++compared;
      worst = std::max(worst, double(angle_between(shown[j], expected[j])));
    }
    // New random weights (1-4 members) for whichever edge comes next.
    for (std::size_t k = 0; k < a.fat_edges().size(); ++k) {
      std::vector<float> w(static_cast<std::size_t>(a.fat_edges()[k].member_count), 0.0f);
      for (int n = 0; n < 4; ++n) {
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
        w[(rng >> 33) % w.size()] += 1.0f;
      }
      ASSERT_TRUE(ch->set_weights_at_next_start(static_cast<int>(k), w));
    }
  }
  std::printf(
      "HDM05 kicks: %d edge starts, members up to %.2f rad from their average; the shown blend "
      "within %.2g rad of it on %ld joints (%ld nearly ambiguous ones not compared)\n",
      starts, widest, worst, compared, ambiguous);
  EXPECT_GT(starts, 30);
  EXPECT_GT(widest, 1.0);  // the members do differ widely
  EXPECT_GT(compared, 20L * starts);
  EXPECT_LT(worst, 1e-3);
}

// Three 60 s runs of random weights (seeds 1-3, as bench quality plays).
std::vector<Synthesis> three_runs(const Asset& a, const CharacterOptions& character) {
  std::vector<Synthesis> runs;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    SynthesisOptions o;
    o.seconds = 60.0;
    o.seed = seed;
    o.character = character;
    auto s = synthesize(a, {}, o);
    EXPECT_TRUE(s) << s.error().to_string();
    if (s) runs.push_back(std::move(*s));
  }
  return runs;
}

// The largest angular acceleration within two frames of a hub over the
// three runs (bench quality's measure), and the largest foot skating.
struct HubFigures {
  double acceleration = 0.0, skating = 0.0;
};
HubFigures hub_figures(const Asset& a, const CharacterOptions& character) {
  HubFigures h;
  for (const Synthesis& s : three_runs(a, character)) {
    std::vector<int> hubs;
    for (std::size_t i = 1; i < s.edges.size(); ++i)
      hubs.push_back(static_cast<int>(std::lround(s.edges[i].start * s.motion.fps())));
    h.acceleration =
        std::max(h.acceleration, largest_near(angular_profile(s.motion), hubs, 2).max_acceleration);
    h.skating = std::max(h.skating, measure_quality(s.motion).foot_skating);
  }
  return h;
}

// The sneaking's hub joins poses whose arms and legs differ by up to
// 0.7 rad; one half-life of 0.07 s took those offsets out at 1.8 times the
// takes' p99 angular acceleration. With each joint's half-life lengthened
// until its spring starts within 1.5 times the asset's p99, the hubs stay
// within the takes' p99, and the longer leg offsets (the anchor's move on
// the same spring) leave the planted feet as still.
TEST(HubBlend, LargeOffsetsEaseOutWithinTheTakesAcceleration) {
  FG_REQUIRE_MOCAP();
  auto c = test::build_sneaking();
  ASSERT_TRUE(c) << c.error().to_string();
  const Asset& a = c->asset;
  std::vector<double> accelerations;
  double take_skating = 0.0;
  for (const Motion& m : c->built.clips) {
    const AngularProfile p = angular_profile(m);
    accelerations.insert(accelerations.end(), p.acceleration.begin(), p.acceleration.end());
    take_skating = std::max(take_skating, measure_quality(m).foot_skating);
  }
  std::sort(accelerations.begin(), accelerations.end());
  const double takes_p99 = accelerations[std::size_t(0.99 * double(accelerations.size() - 1))];
  const HubFigures fitted = hub_figures(a, {});
  // As before: one half-life, offsets free to add to any turn.
  const HubFigures one =
      hub_figures(a, {.inertialization_acceleration = 0.0f, .offset_steps_within_members = false});
  std::printf(
      "sneaking: hub acceleration %.0f rad/s² with fitted half-lives, %.0f with one (takes' p99 "
      "%.0f, the asset's %.0f); largest skating %.4f and %.4f (takes' largest %.4f)\n",
      fitted.acceleration, one.acceleration, takes_p99, double(a.angular_acceleration_p99()),
      fitted.skating, one.skating, take_skating);
  EXPECT_NEAR(a.angular_acceleration_p99(), takes_p99, 0.1 * takes_p99);
  EXPECT_LE(fitted.acceleration, takes_p99);
  EXPECT_GE(one.acceleration, 1.5 * takes_p99);
  EXPECT_LE(fitted.skating, take_skating);
}

// The largest turn of any joint in a frame (bench quality's rotation step).
double largest_turn(const Motion& m) {
  double most = 0.0;
  const AngularProfile p = angular_profile(m);
  for (std::size_t f = 0; f + 1 < p.speed.size(); ++f) most = std::max(most, p.speed[f] / m.fps());
  return most;
}
double largest_turn(const Asset& a, const CharacterOptions& character) {
  double most = 0.0;
  for (const Synthesis& s : three_runs(a, character)) most = std::max(most, largest_turn(s.motion));
  return most;
}

// On the HDM05 kicks a hub's offset (a 0.69 rad mismatch of the left
// wrist) decayed the way the member turned, four frames into a one-member
// edge: 0.97 rad in a frame where the member turns 0.91 and the takes at
// most 0.96. Held within the members' fastest turn, the offset waits.
TEST(HubBlend, OffsetsNeverTurnAJointFasterThanTheMembersFastest) {
  FG_REQUIRE_MOCAP();
  BuildRequest request;
  request.profile = BuildProfile::kKicks;
  auto c = test::build_folder("kicks/hdm05", request);
  ASSERT_TRUE(c) << c.error().to_string();
  const Asset& a = c->asset;
  double takes_most = 0.0;
  for (const Motion& m : c->built.clips) takes_most = std::max(takes_most, largest_turn(m));
  const double bounded = largest_turn(a, {});
  const double free = largest_turn(a, {.offset_steps_within_members = false});
  std::printf(
      "HDM05 kicks: largest turn in a frame %.4f rad with offsets held within the members' "
      "fastest (%.4f), %.4f without; takes' largest %.4f\n",
      bounded, double(a.rotation_step_max()), free, takes_most);
  EXPECT_NEAR(a.rotation_step_max(), takes_most, 1e-3);
  EXPECT_LE(bounded, double(a.rotation_step_max()) + 1e-4);  // the BVH's printed digits
  EXPECT_GT(free, takes_most + 0.01);
}

}  // namespace
}  // namespace fg::rt
