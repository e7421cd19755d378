// What each fat edge holds, in numbers a person can check against the
// motion: how many segments, how long, which end effector moves fastest and
// how fast, how high it rises, and how many of the segments are kicks (a foot
// above 30% of the body height over the floor, as issue 8 defines a kick).
#pragma once

#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"
#include "fatgraph/offline/fat_graph.h"
#include "fatgraph/offline/feet.h"

namespace fg {

// A foot higher than this fraction of the body height over the floor makes
// a segment a kick.
inline constexpr double kKickFootHeight = 0.3;

struct FatEdgeStats {
  int segments = 0;
  double seconds_min = 0.0, seconds_max = 0.0;  // segment durations
  // The end site (named after the joint it hangs from) with the highest peak
  // speed over every member segment, its peak speed (m/s, world frame,
  // root motion included) and its peak height over the floor as a fraction
  // of the body height.
  std::string fastest_effector;
  double peak_speed = 0.0;
  double peak_height = 0.0;
  // Member segments that are kicks, by the foot that rose (a segment where
  // both rise counts for the higher; feet as feet.h finds them).
  int kicks_left = 0, kicks_right = 0;
};

// Statistics of every fat edge of `graph`. `clips` are the corpus's clips at
// the working rate in corpus order (global frame = clip start + local frame),
// sharing one skeleton; `height` the body height in metres (> 0). The floor
// of a clip is the 1st percentile over its frames of the lowest end site.
// Errors: clips that do not hold the graph's frames, a bad height.
Result<std::vector<FatEdgeStats>> fat_edge_stats(const std::vector<const Motion*>& clips,
                                                 const FatGraph& graph, double height);

}  // namespace fg
