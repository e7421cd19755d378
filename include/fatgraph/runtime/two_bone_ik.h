// Two-bone inverse kinematics: turns a hip and a knee so that the ankle
// below them reaches a target, keeping the leg in its own plane of bending
// (the knee keeps pointing where it pointed) and the ankle's world rotation
// unchanged (a planted foot keeps the blend's orientation).
//
// The knee angle comes from the law of cosines on the thigh, the shin and
// the hip-to-target distance; the hip then swings the leg onto the target
// by the smallest rotation. Near full extension the distance is softened
// (it approaches the leg's length exponentially instead of clamping at it)
// because the knee angle's rate grows without bound as the leg straightens:
// a hard clamp makes the knee snap when a target moves out of reach.
#pragma once

#include "fatgraph/core/quat.h"
#include "fatgraph/core/vec3.h"

namespace fg::rt {

// World positions of the three joints and the target, metres.
struct TwoBoneChain {
  Vec3 hip, knee, ankle;
};

// World rotations that solve the chain, applied about the joints: `knee`
// turns the shin about the knee, then `hip` turns the whole leg about the
// hip. Identity when the chain is degenerate (a bone of zero length).
struct TwoBoneSolution {
  Quat hip = quat_identity();
  Quat knee = quat_identity();
  Vec3 ankle{};        // where the ankle ends up (the target, when reachable)
  float reach = 0.0f;  // hip-to-ankle distance used, metres
  // The knee's angle between thigh and shin after the solution (pi: straight),
  // radians; the chain's own when degenerate.
  float knee_angle = 0.0f;
};

// Bounds on the knee's angle between thigh and shin (radians, pi: straight)
// the solution may take: a caller that limits how fast the IK may change
// the knee gives the range around its last angle. Where the target needs an
// angle outside it, the knee stops at the bound and the hip still swings the
// leg onto the target's direction (the ankle then falls short or beyond).
struct KneeRange {
  float least = 0.0f;
  float most = 3.14159265f;
};

// Fraction of the leg's length over which the reach is softened (see the
// top of the file): the ankle comes within 1% of the length of a target at
// the length, and never straightens the knee fully.
// The band starts at the chain's own hip-to-ankle distance where that is
// longer (a target the given leg reaches is met exactly), but never later
// than kLeastSoftReach of the length before it.
inline constexpr float kSoftReach = 0.03f;
inline constexpr float kLeastSoftReach = 0.005f;

// `hinge_axis`: the world axis the knee bends about (the knee's own hinge,
// pointing along cross(hip - knee, ankle - knee) for a normally bent knee;
// need not be unit). While the leg is clearly bent that way (the knee's
// angle's sine above 0.1) the knee turns in the leg's own plane; a leg
// nearly straight, or bent backwards, turns about the hinge, so the knee
// never folds the wrong way when the blend straightens it.
// `knee`: the range the knee's angle is kept in (default: any).
TwoBoneSolution solve_two_bone_ik(const TwoBoneChain& chain, Vec3 target, Vec3 hinge_axis,
                                  KneeRange knee = {});

}  // namespace fg::rt
