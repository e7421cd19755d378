// The time maps a fat edge plays by: smooth, monotone and slope-limited,
// fitted to the DTW correspondence (a registration curve's time warp,
// Kovar & Gleicher 2003, section 4).
//
// Why not the DTW map itself. A DTW path is a staircase: runs of steps in
// one direction make its local slope jump between near 0 and several
// frames per frame. The run time's rate is a weighted sum over members of
// their slopes (or their inverses, Shin & Oh's Eq. (2)); with members whose
// flat and steep pieces fall at different reference times, the blend then
// runs faster (or slower) than any member almost everywhere, and a near-flat
// piece alone plays tens of frames in one. A smooth map whose slope stays
// within a factor of the member's mean slope keeps every member's local
// rate near its own average, so the blend's duration and speed stay between
// its members'.
#pragma once

#include <vector>

#include "fatgraph/offline/dtw.h"

namespace fg {

struct RegistrationCurveOptions {
  // Gaussian smoothing of the DTW map's departure from the straight line,
  // in seconds of the reference (0.1 s: a DTW run of a few frames is
  // smoothed over, a slowing over a quarter of a step is kept).
  double smoothing_s = 0.1;
  // Slopes stay within [mean / limit, mean × limit], mean = the member's
  // length over the reference's (Kovar & Gleicher limit a registration
  // curve's slope for the same reason). >= 1.
  double slope_limit = 2.0;
};

// The dense map at `fps` from the reference's frames (ref_frames of them)
// to the member's (member_frames): element r is the member's fractional
// frame matching reference frame r. `map` is the DTW map at the project's
// rate, `ratio` = fps over the project's rate. The result starts at 0, ends
// at member_frames - 1, and every slope lies within the options' bounds
// (so it is strictly increasing). The reference's own (identity) map comes
// back as the identity. Preconditions: ref_frames >= 2, member_frames >= 2,
// ratio > 0, fps > 0, a valid map.
std::vector<float> fit_registration_curve(const TimeMap& map, int ref_frames, int member_frames,
                                          double ratio, double fps,
                                          const RegistrationCurveOptions& options = {});

}  // namespace fg
