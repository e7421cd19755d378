// Timed input for the viewer (`--script FILE`): the lines of a `fatgraph
// synth` script plus the viewer's own devices, so that tests and demos
// drive the viewer without a person. One event per line, `#` comments,
// times in seconds of viewer time (which runs at a fixed 1/60 s per frame
// under a script, so runs repeat exactly):
//   at T key K            a key press: 1-9 (the action keys), W A S D or
//                         UP LEFT DOWN RIGHT (held for 0.5 s), C (centre)
//   at T stick X Y        the gamepad's left stick, each in [-1, 1], until changed
//   at T click X Y        a left click at window pixel (X, Y) from the top left
//   at T screenshot FILE  a PNG of the window
//   at T crowd N          N crowd characters (0 removes them)
//   at T action NAME|INDEX, at T control U V, at T target X Y Z   as in synth
//   at T mode NAME        switch the panel's mode tab: play, author or parameterize
// Author mode (author_model.h):
//   at T scrub CLIP FRAME show clip CLIP (index) at local frame FRAME
//   at T pointer X Y      the panel's mouse at window pixel (X, Y), held until changed
//   at T button B S       the panel's mouse button B (left, right) going S (down, up)
// Parameterize mode (param_model.h); a run in progress is waited for:
//   at T param-edge N     choose fat edge N and parameterize it
//   at T param-joint NAME choose the joint (auto = automatic), parameterize again
//   at T param-time F     choose the time (reference frame; -1 = automatic), again
//   at T param-pick U V   pick the point of control (U, V) in [-1, 1]^2
//   at T param-weights W0 W1 ...   edit the weights directly (one per member)
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/error.h"

namespace fg::viewer {

// The viewer's modes (its tab bar) and their names on the command line
// (--mode) and in scripts.
enum class ViewerMode { kPlay, kAuthor, kParameterize };
std::optional<ViewerMode> parse_viewer_mode(std::string_view name);

struct ViewerEvent {
  enum class Kind {
    kKey,
    kStick,
    kClick,
    kScreenshot,
    kCrowd,
    kAction,
    kControl,
    kTarget,
    kMode,
    kScrub,
    kPointer,
    kButton,
    kParamEdge,
    kParamJoint,
    kParamTime,
    kParamPick,
    kParamWeights,
  };
  double time = 0.0;
  Kind kind = Kind::kKey;
  std::string text;  // key name, screenshot file, action, mode, mouse button, joint
  float a = 0.0f, b = 0.0f, c = 0.0f;
  std::vector<float> values;  // param-weights
  ViewerMode mode = ViewerMode::kPlay;
  int line = 0;
};

// Errors name `file` and the line. Events come back sorted by time (stable).
[[nodiscard]] Result<std::vector<ViewerEvent>> parse_viewer_script(std::string_view text,
                                                                   const std::string& file);

}  // namespace fg::viewer
