// Acclaim ASF: parsing the skeleton file, and the rig (fg skeleton plus the
// per-bone constants the AMC parser needs) built from it. Private to
// fatgraph::core; asf_amc_reader.h is the public interface.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "acclaim_common.h"
#include "fatgraph/core/error.h"
#include "fatgraph/core/skeleton.h"

namespace fg::acclaim {

// One ASF bone; index 0 is the root.
struct AsfBone {
  std::string name;
  int line = 0;  // where it was defined
  std::array<double, 3> direction{0.0, 0.0, 0.0};
  double length = 0.0;
  bool has_direction = false;
  bool has_length = false;
  std::array<double, 3> axis{0.0, 0.0, 0.0};  // degrees
  RotationOrder axis_order = RotationOrder::kZYX;
  std::vector<Dof> dofs;
  int parent = -1;
  int parent_line = 0;  // hierarchy line naming it as a child
  std::vector<int> children;
};

struct AsfData {
  std::vector<AsfBone> bones;  // [0] = root
  std::map<std::string, int, std::less<>> index;
  double length_unit = 1.0;  // `:units length`
  bool angles_in_degrees = true;
  std::array<double, 3> root_position{0.0, 0.0, 0.0};
};

// Parses an ASF text; `name` names the errors (with their lines).
Result<AsfData> parse_asf(std::string_view text, const std::string& name);

// The skeleton and per-bone constants derived from an ASF.
struct Rig {
  Skeleton skeleton;
  std::vector<int> bone_of_joint;
  std::vector<QuatD> axis;       // C per joint
  std::vector<QuatD> axis_inv;   // C^-1 per joint
  std::vector<int> value_start;  // first AMC value of each bone (by bone index)
  int value_count = 0;
};

// Precondition: `asf` came from parse_asf (bones connected to the root).
Rig build_rig(const AsfData& asf);

}  // namespace fg::acclaim
