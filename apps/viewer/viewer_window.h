// The viewer's window: GLFW, OpenGL 3.3 core and Dear ImGui around a
// ViewerSession. Each frame applies the script's due events, reads the
// devices, updates the mode shown, draws the scene and the panels, and
// takes the screenshots asked for; at the end it writes the report.
#pragma once

#include <string>
#include <vector>

#include "viewer_script.h"
#include "viewer_session.h"

namespace fg::viewer {

struct WindowOptions {
  int width = 1280, height = 720;  // pixels
  // Frames to draw, then exit (fixed 1/60 s steps); 0 = until closed, or
  // with a script until the frame that plays its last event.
  int frames = 0;
  std::vector<ViewerEvent> script;  // in time order
  std::string script_file;          // its name, for messages; empty = no script
  std::string screenshot;           // PNG of the last frame; empty = none
  std::string report;               // JSON at exit; empty = none
  int crowd = 0;                    // crowd characters at the start
  ViewerMode mode = ViewerMode::kPlay;
};

// Prints "fatgraph-viewer: error: MESSAGE" to stderr; returns 1.
int viewer_fail(const std::string& message);

// Opens the window and runs the frame loop. Returns the exit status: 0, or
// 1 after printing why (no display, no OpenGL 3.3, a screenshot or report
// that cannot be written).
int run_window(ViewerSession& session, const WindowOptions& options);

}  // namespace fg::viewer
