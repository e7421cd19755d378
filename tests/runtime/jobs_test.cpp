// The run time as jobs (blend_job.h, forward_kinematics_job.h): over
// caller-owned buffers they compute what the character computes, allocate
// nothing, and refuse every broken field of their contract.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_counter.h"
#include "fatgraph/runtime/blend_job.h"
#include "fatgraph/runtime/character.h"
#include "fatgraph/runtime/forward_kinematics_job.h"
#include "runtime_fixtures.h"

namespace fg::rt {
namespace {

const test::CompiledCorpus& walk() {
  static const test::CompiledCorpus c = test::synthetic_walk_asset();
  return c;
}

Quat yaw(float angle) { return {std::cos(0.5f * angle), 0.0f, std::sin(0.5f * angle), 0.0f}; }

// A character without inertialization or foot locking shows its blend as
// it is: the job given its members, weights and time must give its pose.
TEST(BlendJob, GivesTheCharactersPoseFromItsMembersWeightsAndTime) {
  const Asset& a = walk().asset;
  auto ch = Character::create(a, {.inertialization_halflife = 0.0f, .foot_locking = false});
  ASSERT_TRUE(ch);
  const auto joints = static_cast<std::size_t>(a.joint_count());
  const int edge_members = a.fat_edges()[0].member_count;
  std::vector<float> scratch(BlendJob::scratch_floats(a, static_cast<std::size_t>(edge_members)));
  std::vector<std::int32_t> index_scratch(
      BlendJob::scratch_indices(static_cast<std::size_t>(edge_members)));
  std::vector<std::int32_t> members(static_cast<std::size_t>(edge_members));
  std::vector<float> weights(static_cast<std::size_t>(edge_members));
  std::vector<Quat> fresh(joints), seeded(joints), previous(joints), at_start(joints);
  std::vector<float> w(static_cast<std::size_t>(edge_members), 0.0f);
  std::uint64_t rng = 17, seen = 0;
  double worst_fresh = 0.0, worst_seeded = 0.0, worst_height = 0.0;
  bool have_previous = false;
  long allocations = 0, edge_starts = 0;
  for (int f = 0; f < 30 * 30; ++f) {
    const std::uint64_t started_before = ch->edges_started();
    if (ch->edges_started() != seen) {
      seen = ch->edges_started();
      std::fill(w.begin(), w.end(), 0.0f);
      for (int k = 0; k < 3; ++k) {
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
        w[(rng >> 33) % w.size()] += 1.0f + float(k);
      }
      ASSERT_TRUE(ch->set_weights_at_next_start(0, w));
    }
    ch->update(1.0f / 30.0f);
    // An edge that started in this frame (or the first frame) was converged
    // at its start from its heaviest member, then stepped once to now.
    const bool edge_start = !have_previous || ch->edges_started() != started_before;
    edge_starts += edge_start;
    const auto active = ch->active_member_indices();
    for (std::size_t k = 0; k < active.size(); ++k) {
      members[k] = active[k] - a.fat_edges()[0].first_member;
      weights[k] = ch->active_member_weights()[k];
    }
    float height = 0.0f;
    BlendJob job{.asset = &a,
                 .fat_edge = ch->fat_edge(),
                 .members = std::span(members.data(), active.size()),
                 .weights = std::span(weights.data(), active.size()),
                 .reference_frame = ch->reference_frame(),
                 .scratch = scratch,
                 .index_scratch = index_scratch,
                 .rotations = fresh,
                 .root_height = &height};
    test::start_counting_allocations();
    const Status first = job.run();
    // Seeded with its own last output, one step (as the character runs);
    // at an edge's start, seeded as the character seeds it.
    Status converged = Ok{};
    if (edge_start) {
      BlendJob start = job;
      start.reference_frame = 0.0f;
      start.iterations = kMaxBlendIterations;
      start.rotations = at_start;
      converged = start.run();
    }
    job.iterations = 1;
    job.seed = edge_start ? std::span<const Quat>(at_start) : std::span<const Quat>(previous);
    job.rotations = seeded;
    const Status second = job.run();
    allocations += test::stop_counting_allocations();
    ASSERT_TRUE(first) << first.error().to_string();
    ASSERT_TRUE(second) << second.error().to_string();
    ASSERT_TRUE(converged) << converged.error().to_string();
    std::copy(seeded.begin(), seeded.end(), previous.begin());
    have_previous = true;
    const auto shown = ch->local_rotations();
    for (std::size_t j = 0; j < joints; ++j) {
      // The root: the job's is in the heading frame.
      const Quat expect = j == 0 ? conjugate(yaw(ch->heading())) * shown[0] : shown[j];
      worst_fresh = std::max(worst_fresh, double(angle_between(fresh[j], expect)));
      worst_seeded = std::max(worst_seeded, double(angle_between(seeded[j], expect)));
    }
    worst_height = std::max(worst_height, double(std::fabs(height - ch->root().translation.y)));
  }
  std::printf(
      "blend job against the character: %.2g rad (4 steps from the heaviest member), %.2g rad "
      "(1 step from its last, or converged at its edge's start: %ld starts), root height %.2g m\n",
      worst_fresh, worst_seeded, edge_starts, worst_height);
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(edge_starts, 10);  // 30 s of edges about a second long
  // Seeded as the character seeds itself, the job computes the very same
  // blend (1.4e-7 rad measured). From the heaviest member it converges to
  // the exact weighted average, which the character's one power step per
  // frame trails by up to 0.007 rad (measured; 8 steps give the same) on
  // fast joints whose members differ most.
  EXPECT_LT(worst_fresh, 0.01);
  EXPECT_LT(worst_seeded, 1e-5);
  EXPECT_LT(worst_height, 1e-5);
}

TEST(BlendJob, RefusesEveryBrokenField) {
  const Asset& a = walk().asset;
  const auto joints = static_cast<std::size_t>(a.joint_count());
  std::vector<float> scratch(BlendJob::scratch_floats(a, 2));
  std::vector<std::int32_t> index_scratch(BlendJob::scratch_indices(2));
  const std::int32_t members[] = {0, 1};
  const float weights[] = {0.5f, 0.5f};
  std::vector<Quat> out(joints);
  const BlendJob good{.asset = &a,
                      .fat_edge = 0,
                      .members = members,
                      .weights = weights,
                      .reference_frame = 1.5f,
                      .scratch = scratch,
                      .index_scratch = index_scratch,
                      .rotations = out};
  ASSERT_TRUE(good.validate());
  ASSERT_TRUE(good.run());
  auto refused = [&](BlendJob job, const char* words) {
    const Status s = job.run();
    EXPECT_FALSE(s) << words;
    if (!s) {
      EXPECT_NE(s.error().message.find(words), std::string::npos) << s.error().message;
    }
  };
  BlendJob j = good;
  j.asset = nullptr;
  refused(j, "no asset");
  j = good;
  j.fat_edge = 99;
  refused(j, "does not exist");
  const std::int32_t stranger[] = {0, a.fat_edges()[0].member_count};
  j = good;
  j.members = stranger;
  refused(j, "is not one of");
  j = good;
  j.weights = std::span(weights, 1);
  refused(j, "one size");
  const float bad_weights[] = {NAN, 1.0f};
  j = good;
  j.weights = bad_weights;
  refused(j, "finite");
  const float no_sum[] = {0.0f, 0.0f};
  j = good;
  j.weights = no_sum;
  refused(j, "sum");
  j = good;
  j.reference_frame = -0.5f;
  refused(j, "reference frame");
  j.reference_frame = NAN;
  refused(j, "reference frame");
  j = good;
  j.iterations = 0;
  refused(j, "iterations");
  std::vector<Quat> short_pose(joints - 1);
  j = good;
  j.rotations = short_pose;
  refused(j, "output");
  j = good;
  j.seed = short_pose;
  refused(j, "seed");
  j = good;
  j.scratch = std::span(scratch.data(), scratch.size() - 1);
  refused(j, "scratch");
}

TEST(ForwardKinematicsJob, GivesTheCharactersWorldTransformsAndRefusesBrokenFields) {
  const Asset& a = walk().asset;
  auto ch = Character::create(a);
  ASSERT_TRUE(ch);
  for (int f = 0; f < 45; ++f) ch->update(1.0f / 30.0f);
  std::vector<Transform> out(static_cast<std::size_t>(a.joint_count()));
  const ForwardKinematicsJob job{.asset = &a,
                                 .rotations = ch->local_rotations(),
                                 .root_position = ch->root().translation,
                                 .out = out};
  test::start_counting_allocations();
  const Status s = job.run();
  EXPECT_EQ(test::stop_counting_allocations(), 0);
  ASSERT_TRUE(s);
  const auto expected = ch->forward_kinematics();
  for (std::size_t j = 0; j < out.size(); ++j) {
    EXPECT_EQ(out[j].translation.x, expected[j].translation.x);
    EXPECT_EQ(out[j].translation.y, expected[j].translation.y);
    EXPECT_EQ(out[j].translation.z, expected[j].translation.z);
  }
  ForwardKinematicsJob bad = job;
  bad.out = std::span(out.data(), out.size() - 1);
  EXPECT_FALSE(bad.run());
  bad = job;
  bad.root_position.x = INFINITY;
  EXPECT_FALSE(bad.run());
  bad = job;
  bad.asset = nullptr;
  EXPECT_FALSE(bad.validate());
}

}  // namespace
}  // namespace fg::rt
