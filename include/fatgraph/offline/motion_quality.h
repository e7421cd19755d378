// Measures of synthesized motion, the same for a synthesized clip and for
// the sources it came from (DESIGN.md "Quality, measured").
//
// - Feet: the lowest joint on average, and the lowest joint neither above
//   nor below it in the tree (the other foot).
// - Contact: a foot is in contact in a frame when it is within 2.5% of the
//   body height of its own lowest level (5th percentile of its height) and
//   moves slower than 0.5 body heights per second (about 0.85 m/s; a
//   swinging foot moves at 3-5 m/s). Foot skating is the mean horizontal
//   speed of the feet over contact frames, in body heights per second.
// - Smoothness: the largest frame-to-frame change of any joint's local
//   rotation (radians, over all frames and joints, the root's world rotation
//   included) and the largest angular acceleration (rad/s², second
//   difference of the rotation), with their 99th percentiles over frames.
#pragma once

#include <vector>

#include "fatgraph/core/motion.h"

namespace fg {

struct MotionQuality {
  int frames = 0;
  double seconds = 0.0;
  double height = 0.0;  // metres (measured, as import does)
  int nan_values = 0;   // non-finite rotation or translation components
  int foot_joints[2] = {-1, -1};
  double contact_fraction = 0.0;   // of foot-frames
  double foot_skating = 0.0;       // body heights per second
  double max_rotation_step = 0.0;  // radians per frame
  double p99_rotation_step = 0.0;
  double max_angular_acceleration = 0.0;  // rad/s²
  double p99_angular_acceleration = 0.0;
  double root_speed_mean = 0.0;  // m/s, horizontal
  double root_speed_max = 0.0;
};

// Precondition: validate_motion() is empty except for non-finite values,
// which are counted and skipped.
MotionQuality measure_quality(const Motion& motion);

// Joint angular speed (rad/s) and acceleration (rad/s²) per frame: the
// largest over joints, the root's world rotation included. Frames at the
// ends get the nearest defined value. Empty for fewer than 3 frames.
struct AngularProfile {
  std::vector<double> speed, acceleration;
};
AngularProfile angular_profile(const Motion& motion);

// The largest speed and acceleration of `profile` within `window` frames of
// each of `frames` (e.g. the hub transitions of a synthesized clip).
struct NearFrames {
  double max_speed = 0.0, max_acceleration = 0.0;
};
NearFrames largest_near(const AngularProfile& profile, const std::vector<int>& frames, int window);

// Knee angle steps: per frame f (0 .. frames - 2), the largest change over
// the legs (foot_contacts.h's find_legs) of the knee's angle between the
// thigh and the shin from frame f to f + 1, radians. Empty for a motion
// with fewer than 2 frames or no legs.
std::vector<double> knee_angle_steps(const Motion& motion);

// The p-quantile (0..1) of the values, 0 when empty.
double quantile(std::vector<double> values, double p);

}  // namespace fg
