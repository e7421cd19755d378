// Legs and their contacts with the floor, found in the data (the run time's
// foot locking, runtime/character.h, and the knee measure of
// motion_quality.h use them).
//
// Legs. The feet are the lowest joint on average and the lowest joint
// neither above nor below it in the tree (the same two feet the quality
// measures use). Above each, the ankle is the first joint (the foot itself
// or an ancestor) whose bone from its parent is long (at least 15% of the
// body height: a shin, not a foot or a toe); the knee is the first long
// bone's joint above the ankle (the thigh's end); the hip is the knee's
// parent, moved up past joints at the same place (twist joints). A foot
// with no such chain, or one whose hip would be the root, has no leg: the
// IK would turn the whole body.
//
// Contacts. A leg's contact joint is planted in a frame when it lies within
// 2.5% of the body height above its own floor (the 5th percentile of its
// height over the take) and moves slower than 0.5 body heights per second
// (motion_quality.h's definition), after closing gaps of up to 0.07 s and
// dropping plants shorter than 0.1 s (a foot brushing the floor in a swing).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fatgraph/core/motion.h"
#include "fatgraph/runtime/asset.h"

namespace fg {

// Legs of `skeleton` from the mean height of each joint (metres, one value
// per joint) and the body height (metres): zero, one or two legs, the
// lowest foot first.
std::vector<rt::Leg> find_legs(const Skeleton& skeleton, std::span<const double> mean_heights,
                               double height);

// The same from takes on one skeleton (every few frames of each), with each
// knee's hinge (rt::Leg::hinge) from the same frames.
std::vector<rt::Leg> find_legs(const std::vector<Motion>& takes, double height);

// Per frame of `take`, 1 when `leg`'s contact joint is planted (see the top
// of the file). `positions` are the take's global joint positions
// (global_positions(), frame-major), `height` the body height in metres.
std::vector<std::uint8_t> label_contacts(const Motion& take, std::span<const Vec3> positions,
                                         const rt::Leg& leg, double height);

}  // namespace fg
