// Which end sites are feet, by the names of the joints above them: the
// readers keep names as the files give them ("LeftToe", "LeftToeBase",
// "lfoot", "RightAnkle"), and nothing else in a BVH or ASF says what a
// bone is.
#pragma once

#include <vector>

#include "fatgraph/core/skeleton.h"

namespace fg {

// End sites (indices into Skeleton::end_sites) hanging at most three bones
// below a joint whose name holds "foot", "toe" or "ankle" (any case), split
// by side from that joint's "left"/"l" or "right"/"r" prefix. Either side
// may be empty.
struct FeetEndSites {
  std::vector<int> left, right;
};
FeetEndSites find_feet(const Skeleton& skeleton);

}  // namespace fg
