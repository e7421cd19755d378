// How many frames a motion of a given length has at a given rate: the one
// formula every command uses (synth, import's resampling, bench runtime).
#pragma once

#include <cmath>

namespace fg {

// floor(seconds * fps) + 1 (the first and the last frame both kept), where a
// product within 1e-9 (relative) of a whole number counts as that number:
// 4.1 * 30 is 122.99999999999999 in doubles and must give 124 frames, not
// 123. A double so that callers bound the count before they cast it;
// `seconds` and `fps` are finite and not negative.
inline double frame_count_for(double seconds, double fps) {
  const double x = seconds * fps;
  const double nearest = std::round(x);
  const double steps =
      std::fabs(x - nearest) <= 1e-9 * std::fmax(1.0, std::fabs(x)) ? nearest : std::floor(x);
  return steps + 1.0;
}

}  // namespace fg
