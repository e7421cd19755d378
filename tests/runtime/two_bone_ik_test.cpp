// Two-bone IK: a reachable target is reached with the bone lengths kept, an
// unreachable one is approached along its direction without snapping the
// knee straight, and a straight leg bends about its hinge, never backwards.
#include "fatgraph/runtime/two_bone_ik.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace fg::rt {
namespace {

// Hip at the origin, thigh and shin 0.45 m and 0.42 m, knee bent forward
// (+Z) by the given angle; its hinge (cross(hip - knee, ankle - knee)) is -X.
TwoBoneChain bent_leg(float knee_bend) {
  TwoBoneChain c;
  c.hip = {0.0f, 0.0f, 0.0f};
  c.knee = {0.0f, -0.45f * std::cos(0.3f * knee_bend), 0.45f * std::sin(0.3f * knee_bend)};
  const float shin = 0.3f * knee_bend - knee_bend;  // the shin leans back
  c.ankle = c.knee + Vec3{0.0f, -0.42f * std::cos(shin), 0.42f * std::sin(shin)};
  return c;
}

Vec3 about_pivot(Quat q, Vec3 pivot, Vec3 p) { return pivot + rotate(q, p - pivot); }

// The solution applied to the chain: the knee's turn, then the hip's.
TwoBoneChain apply(const TwoBoneChain& c, const TwoBoneSolution& s) {
  TwoBoneChain out = c;
  out.ankle = about_pivot(s.knee, c.knee, c.ankle);
  out.knee = about_pivot(s.hip, c.hip, c.knee);
  out.ankle = about_pivot(s.hip, c.hip, out.ankle);
  return out;
}

TEST(TwoBoneIk, ReachesEveryTargetInsideTheSoftZoneAndKeepsTheBones) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const TwoBoneChain leg = bent_leg(0.6f);
  const Vec3 hinge{-1.0f, 0.0f, 0.0f};
  int tried = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 target{0.6f * u(rng), -0.3f + 0.6f * u(rng), 0.6f * u(rng)};
    const float d = length(target);
    // Inside the folded and the softened lengths.
    if (d < 0.05f || d > (1.0f - kSoftReach) * 0.87f) continue;
    ++tried;
    const TwoBoneSolution s = solve_two_bone_ik(leg, target, hinge);
    const TwoBoneChain out = apply(leg, s);
    EXPECT_LT(length(out.ankle - target), 1e-4f)
        << "target " << target.x << " " << target.y << " " << target.z;
    EXPECT_LT(length(s.ankle - out.ankle), 1e-4f);
    EXPECT_NEAR(length(out.knee - out.hip), 0.45f, 1e-4f);
    EXPECT_NEAR(length(out.ankle - out.knee), 0.42f, 1e-4f);
  }
  EXPECT_GT(tried, 500);
}

TEST(TwoBoneIk, OutOfReachStaysShortOfStraightAndMovesSmoothly) {
  const TwoBoneChain leg = bent_leg(0.8f);
  const Vec3 hinge{-1.0f, 0.0f, 0.0f};
  float last_reach = 0.0f;
  for (int k = 0; k <= 100; ++k) {
    // A target moving straight down from 0.7 m to 1.2 m below the hip.
    const float depth = 0.7f + 0.005f * static_cast<float>(k);
    const TwoBoneSolution s = solve_two_bone_ik(leg, {0.0f, -depth, 0.1f}, hinge);
    const TwoBoneChain out = apply(leg, s);
    // Never past straight, along the target's direction, the reach growing
    // steadily (no snap): at most the target's own step.
    EXPECT_LE(s.reach, 0.87f);
    EXPECT_LT(length(cross(normalize(out.ankle), normalize(Vec3{0.0f, -depth, 0.1f}))), 1e-4f);
    if (k > 0) {
      EXPECT_GE(s.reach, last_reach - 1e-6f);
      EXPECT_LE(s.reach - last_reach, 0.0051f);
    }
    last_reach = s.reach;
  }
  EXPECT_GT(last_reach, 0.86f);  // within 1% of the length far out
}

TEST(TwoBoneIk, AStraightLegBendsForwardAboutItsHinge) {
  TwoBoneChain straight;
  straight.hip = {0.0f, 0.0f, 0.0f};
  straight.knee = {0.0f, -0.45f, 0.0f};
  straight.ankle = {0.0f, -0.87f, 0.0f};
  // A knee forward (+Z) of the hip-ankle line has cross(hip - knee, ankle -
  // knee) along -X: that hinge bends a straight leg forward, and a leg bent
  // backwards (the knee behind the line) forward too.
  for (float back : {0.0f, 0.05f}) {
    TwoBoneChain leg = straight;
    leg.knee.z = -back * 0.45f;  // slightly hyperextended: the knee behind the line
    const TwoBoneSolution s = solve_two_bone_ik(leg, {0.0f, -0.7f, 0.0f}, {-1.0f, 0.0f, 0.0f});
    const TwoBoneChain out = apply(leg, s);
    EXPECT_LT(length(out.ankle - Vec3{0.0f, -0.7f, 0.0f}), 1e-4f);
    EXPECT_GT(out.knee.z, 0.1f) << "the knee folds forward";
  }
}

TEST(TwoBoneIk, DegenerateChainsAreLeftAlone) {
  TwoBoneChain zero;
  zero.hip = zero.knee = {0.0f, 0.0f, 0.0f};
  zero.ankle = {0.0f, -0.4f, 0.0f};
  const TwoBoneSolution s = solve_two_bone_ik(zero, {0.0f, -0.2f, 0.1f}, {1.0f, 0.0f, 0.0f});
  EXPECT_EQ(s.hip.w, 1.0f);
  EXPECT_EQ(s.knee.w, 1.0f);
  const TwoBoneSolution n =
      solve_two_bone_ik(bent_leg(0.5f), {NAN, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f});
  EXPECT_EQ(n.hip.w, 1.0f);
}

// A knee range the target's angle lies outside stops the knee at the bound;
// the hip still turns the leg onto the target's direction, and the solution
// says the angle it took. Inside the range the solution is the free one.
TEST(TwoBoneIk, AKneeRangeStopsTheKneeAtItsBound) {
  const TwoBoneChain leg = bent_leg(0.6f);
  const Vec3 hinge{-1.0f, 0.0f, 0.0f};
  const Vec3 target{0.0f, -0.6f, 0.25f};
  const TwoBoneSolution free = solve_two_bone_ik(leg, target, hinge);
  auto angle = [](const TwoBoneChain& c) {
    const Vec3 up = c.hip - c.knee, down = c.ankle - c.knee;
    return std::acos(std::clamp(dot(up, down) / (length(up) * length(down)), -1.0f, 1.0f));
  };
  const float free_angle = angle(apply(leg, free));
  EXPECT_NEAR(free.knee_angle, free_angle, 1e-4f);
  EXPECT_LT(length(apply(leg, free).ankle - target), 1e-4f);
  const TwoBoneSolution same =
      solve_two_bone_ik(leg, target, hinge, {free_angle - 0.1f, free_angle + 0.1f});
  EXPECT_LT(length(apply(leg, same).ankle - apply(leg, free).ankle), 1e-5f);
  for (const float bound : {free_angle - 0.2f, free_angle + 0.2f}) {
    const KneeRange range = bound < free_angle ? KneeRange{0.0f, bound} : KneeRange{bound, 3.0f};
    const TwoBoneSolution held = solve_two_bone_ik(leg, target, hinge, range);
    const TwoBoneChain out = apply(leg, held);
    EXPECT_NEAR(angle(out), bound, 1e-4f);
    EXPECT_NEAR(held.knee_angle, bound, 1e-6f);
    EXPECT_NEAR(length(out.ankle - out.hip), held.reach, 1e-4f);
    // Short of the target or beyond it, but on the line from the hip to it.
    const Vec3 along = normalize(target - leg.hip);
    EXPECT_GT(dot(normalize(out.ankle - out.hip), along), 1.0f - 1e-5f);
    EXPECT_GT(length(out.ankle - target), 0.02f);
  }
}

}  // namespace
}  // namespace fg::rt
