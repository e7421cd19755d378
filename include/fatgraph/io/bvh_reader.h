// Reading Biovision Hierarchy (BVH) files.
//
// Accepts the dialects found in real data: any of the six rotation orders per
// joint (mixed in one file), 3- and 6-channel joints, position channels on
// any joint (their values replace the joint's OFFSET, as Blender reads them),
// End Sites or bare leaf joints, CRLF/LF/CR line ends, tabs, numbers like
// ".0083333" or "-0.00000". Values are returned in the file's own units;
// import_motion() converts to metres.
//
// Limits (anything larger is refused with an error, never allocated):
// kMaxJoints joints, kMaxFrames frames, and a frame count that the bytes
// left in the file could actually hold.
#pragma once

#include <string>
#include <string_view>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg {

inline constexpr int kMaxBvhJoints = 4096;
inline constexpr int kMaxBvhFrames = 50'000'000;

struct BvhReadOptions {
  // Frame rate to use when the file says "Frame Time: 0". Zero means: refuse
  // such a file with an error asking for the rate.
  double fps_if_unknown = 0.0;
};

// Parses BVH text; `name` is used in error messages.
Result<Motion> parse_bvh(std::string_view text, const std::string& name,
                         const BvhReadOptions& options = {});

// Reads and parses a BVH file.
Result<Motion> read_bvh(const std::string& path, const BvhReadOptions& options = {});

}  // namespace fg
