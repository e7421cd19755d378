// Global frames of a project (project.h, "Frames") and their text form
// "CLIP:FRAME", in which command lines and messages name a frame.
// project.h includes this header.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"

namespace fg {

struct Project;

// First global frame of every clip, and the total at the end (size clips + 1).
std::vector<int> clip_first_frames(const Project& project);

// "CLIP:FRAME" to a global frame. CLIP is a clip index (all digits) or the
// stem of a clip's file name ("144_03" for .../144_03.bvh; it must name one
// clip only, and a number that is also another clip's stem is refused);
// FRAME is a local frame at the working rate inside that clip.
Result<int> parse_frame_ref(const Project& project, std::string_view text);

// Whether `text` can be a CLIP:FRAME whatever the clips: the form, and
// numbers that fit an int (an error saying which). For command-line checks.
Status check_frame_ref_syntax(std::string_view text);

// A global frame as "CLIP:FRAME" with the clip's stem when it is unique
// among the clips, else its index. Precondition: 0 <= frame < total frames.
std::string format_frame_ref(const Project& project, int frame);

}  // namespace fg
