// Reading Acclaim skeleton (ASF) and motion (AMC) files, as written by Vicon
// BodyBuilder for the CMU and HDM05 databases.
//
// Each ASF bone becomes one joint placed at the bone's start; a bone's
// direction * length becomes the offset of its children (and of an End Site
// when it has none). The ASF `axis` frame C of a bone and its dof rotation M
// combine into the local rotation C * M * C^-1, so the skeleton's zero pose is
// the ASF rest pose. Handles partial dofs (`rx`, `rx rz`, ...), `angle deg` or
// `rad`, `:DEGREES`/`:RADIANS`, root angles beyond +-180, frame-number lines,
// Latin-1 bytes in comments and mixed line ends. Rotation lists act first to
// last: dof "rx ry rz" is M = Rz Ry Rx and `axis ... XYZ` is fg's kZYX. A
// bone missing from an AMC frame keeps its previous frame's values. Lengths are returned in ASF
// units; `length_unit_m` says how many metres one unit is (the ASF
// `:units length L` means 1/L inch per unit).
#pragma once

#include <string>
#include <string_view>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg {

struct AsfAmcReadOptions {
  // AMC files do not store their rate. 0 means: take it from a "_NNN"
  // suffix of the AMC file name (HDM05's convention), else 120.
  double fps = 0.0;
};

struct AsfAmcClip {
  Motion motion;
  double length_unit_m = 0.0254 / 0.45;
};

Result<AsfAmcClip> parse_asf_amc(std::string_view asf_text, const std::string& asf_name,
                                 std::string_view amc_text, const std::string& amc_name,
                                 const AsfAmcReadOptions& options = {});

Result<AsfAmcClip> read_asf_amc(const std::string& asf_path, const std::string& amc_path,
                                const AsfAmcReadOptions& options = {});

// The skeleton of an ASF file alone (no motion), in ASF units, with the
// file's unit: a character skeleton for clips of other performers.
struct AsfSkeleton {
  Skeleton skeleton;
  double length_unit_m = 0.0254 / 0.45;
};
Result<AsfSkeleton> read_asf_skeleton(const std::string& asf_path);

// The ASF that belongs to an AMC when none is given: among the .asf files in
// the AMC's folder, the one whose stem is the longest prefix of the AMC's
// name (HDM_bd.asf for HDM_bd_..._120.amc); failing that, the only .asf
// there. Returns the empty string when there is none or it is ambiguous.
std::string find_asf_for_amc(const std::string& amc_path);

}  // namespace fg
