// Which joints carry the body, and which are scaffolding fixed in the world.
//
// Some exporters write a root joint that never moves (it stays at the world
// origin, or at some constant place) with the hips below it carrying the
// body's translation and rotation. Such a fixed point is no part of the pose:
// it must not enter the pose metric, the height, or root motion. The *body
// root* is the joint that does carry the body; every consumer of "the root"
// (root motion, facing, height) uses it instead of joint 0.
#pragma once

#include <vector>

#include "fatgraph/core/motion.h"

namespace fg {

// How far a joint may drift over the clip and still count as fixed, as a
// fraction of the skeleton's size (skeleton_size()): 1e-5, i.e. about 60 µm
// for an adult. Scaffolding joints are computed from the same constant
// values every frame, so they drift by float rounding only (~1e-7 of their
// distance from the origin); a joint of a captured body moves by marker
// noise alone (0.1 mm and more) even in a still stance, and a body rotation
// of 1e-5 rad moves the far end of the skeleton by this much too.
inline constexpr double kFixedJointTolerance = 1e-5;

// The skeleton's size in the motion's units: the summed length of the rest
// offsets of every joint without position channels (the root excluded) and
// of every end site, i.e. the total bone length. Independent of where the
// scaffolding puts the body, and of the pose.
double skeleton_size(const Skeleton& skeleton);

// The body root: starting at joint 0 and walking down, the first joint whose
// world transform is not constant over the clip. A joint with a constant
// transform and exactly one child joint is above the body, so the walk goes
// on to that child; a constant joint with no child or with several children
// stops the walk (its children may hang off it in different ways, so it is
// the body's common ancestor). A moving joint with exactly one child joint
// that branches (the hips, with the legs and the spine below) is a root
// bone carrying the body's path and heading, as game rigs have (Unreal's
// "root", iClone's "RL_BoneRoot"): the walk goes on to that child too, so
// such a take and a hips-rooted one give the same body. "Constant": over every frame, the position
// moves at most kFixedJointTolerance × skeleton_size() from frame 0's, and
// the rotation turns at most kFixedJointTolerance radians from frame 0's.
// Returns 0 for an ordinary file, and for a clip in which no joint moves (a
// single frame, a frozen pose: nothing tells scaffolding from body there). Root motion (the body's
// path over the floor and its facing) is this joint's world transform.
int find_body_root(const Motion& motion);

// Per joint, whether the joint is fixed in the world over the clip while the
// body moves: its world position stays within kFixedJointTolerance ×
// skeleton_size() of frame 0's in every frame. Only scaffolding is fixed
// (the static root above the body, or a static reference joint beside it);
// weights use this to leave such points out of the pose metric. A clip in
// which no joint moves at all (a single frame, a frozen pose) has no body to
// tell scaffolding from, so every entry is false there. Size: joint_count.
std::vector<bool> joints_fixed_in_world(const Motion& motion);

}  // namespace fg
