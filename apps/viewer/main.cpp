// fatgraph-viewer: play a compiled fat graph live (play mode), steering a
// character with a gamepad's left stick, the keyboard or the mouse on the
// parameter pad, choosing actions at hubs by key, and clicking targets; a
// crowd mode; parameterize mode (a fat edge's 2D space drawn, points picked
// and weights edited, played live); a scripted headless mode for tests
// (--script, --frames, --screenshot, --report, --mode). This file reads the
// command line and opens the session (viewer_session); the window and its
// frame loop are viewer_window, the logic play_model / param_model /
// author_model / camera / viewer_script, the GL renderer.
#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/core/output_guard.h"
#include "fatgraph/io/motion_files.h"
#include "fatgraph/offline/build_profile.h"
#include "fatgraph/offline/project.h"
#include "viewer_script.h"
#include "viewer_session.h"
#include "viewer_window.h"

namespace {

using namespace fg;
using namespace fg::viewer;

int fail(const std::string& m) { return viewer_fail(m); }

// A usage error, as `fatgraph` reports one: one line and exit status 2.
int usage_error(const std::string& m) {
  viewer_fail(m);
  return 2;
}

// Scripts are small; a cap keeps --script /dev/zero or a huge file from
// taking all memory (read_regular_file also refuses FIFOs and folders).
constexpr std::uint64_t kMaxScriptBytes = 64u << 20;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fatgraph-viewer: play a fat graph live"};
  std::vector<std::string> files;
  std::string script_file, shot, report_file, mode_name = "play", project_output,
                                              profile_name = "general";
  int frames = 0, width = 1280, height = 720, crowd = 0;
  app.add_option("inputs", files,
                 "A compiled asset (.fg), a project (.fgproj), or motion files and folders of "
                 "them (.bvh, .amc, .fbx, .gltf, .glb, .dae) to build as `fatgraph build` does")
      ->required();
  app.add_option("-o,--output", project_output,
                 "For motion files: the project file author mode saves to (default: edits are "
                 "not saved)");
  app.add_option("--profile", profile_name,
                 "For motion files: the build's settings, general or kicks (as `fatgraph build`)")
      ->check(CLI::IsMember({"general", "kicks"}));
  app.add_option("--script", script_file, "Timed input events (see viewer_script.h)");
  app.add_option("--frames", frames,
                 "Draw this many frames, then exit (fixed 1/60 s steps). With --script and no "
                 "--frames the run ends with the frame that plays the script's last event")
      ->check(CLI::Range(1, 10000000));
  app.add_option("--screenshot", shot, "PNG of the last frame (of --frames or of the script)");
  app.add_option("--report", report_file, "JSON at exit: frames, frame times, the character");
  app.add_option("--width", width, "Window width (default 1280)")->check(CLI::Range(320, 8192));
  app.add_option("--height", height, "Window height (default 720)")->check(CLI::Range(240, 8192));
  app.add_option("--crowd", crowd, "Crowd characters at the start")->check(CLI::Range(0, 20000));
  app.add_option("--mode", mode_name, "The mode tab at the start: play, author or parameterize")
      ->check(CLI::IsMember({"play", "author", "parameterize"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a usage error exits 2, as fatgraph's do.
    return app.exit(e) == 0 ? 0 : 2;
  }
  ViewerMode mode = parse_viewer_mode(mode_name).value_or(ViewerMode::kPlay);

  // What the run reads, which nothing it writes may replace (the output
  // guard of every fatgraph command, core/output_guard.h).
  std::vector<std::string> inputs = expand_motion_inputs(files);
  inputs.push_back(script_file);
  auto refuse_outputs = [&](const std::vector<ViewerEvent>& events) -> std::optional<int> {
    for (const auto& [option, out] :
         {std::pair{"--report", &report_file}, std::pair{"--screenshot", &shot},
          std::pair{"--output", &project_output}})
      if (Status s = check_output_is_no_input(*out, inputs); !s)
        return usage_error(s.error().to_string() + " (option " + option + ")");
    for (const ViewerEvent& e : events)
      if (e.kind == ViewerEvent::Kind::kScreenshot)
        if (Status s = check_output_is_no_input(e.text, inputs); !s)
          return usage_error(script_file + ":" + std::to_string(e.line) + ": " +
                             s.error().to_string());
    return std::nullopt;
  };
  if (auto refused = refuse_outputs({})) return *refused;

  std::vector<ViewerEvent> script;
  if (!script_file.empty()) {
    auto text = read_regular_file(script_file, kMaxScriptBytes);
    if (!text) return fail(text.error().to_string());
    auto parsed = parse_viewer_script(*text, script_file);
    if (!parsed) return fail(parsed.error().to_string());
    script = std::move(*parsed);
  }
  if (auto refused = refuse_outputs(script)) return *refused;
  const bool built = !files.empty() && !files[0].ends_with(".fg") && !files[0].ends_with(".fgproj");
  if (!built && !project_output.empty())
    return usage_error("--output is for motion files (a build); " + files[0] + " is not one");
  if (!built && profile_name != "general")
    return usage_error("--profile is for motion files (a build); " + files[0] + " is not one");
  if (built)
    std::cerr << "fatgraph-viewer: building the graph of " << files.size() << " input(s)\n";
  SessionInputs session_inputs;
  session_inputs.files = files;
  session_inputs.profile = parse_build_profile(profile_name).value_or(BuildProfile::kGeneral);
  session_inputs.project_output = project_output;
  auto opened_session = ViewerSession::open(session_inputs);
  if (!opened_session) return fail(opened_session.error().to_string());
  ViewerSession& session = **opened_session;
  // Every action the script names, before the window opens (synth refuses
  // them the same way).
  for (const ViewerEvent& e : script)
    if (e.kind == ViewerEvent::Kind::kAction && session.asset().find_fat_edge(e.text) < 0)
      return fail(script_file + ":" + std::to_string(e.line) + ": no fat edge named '" +
                  e.text.substr(0, 60) + "' (give a name or an index 0.." +
                  std::to_string(session.asset().fat_edges().size() - 1) + ")");
  // Author mode: a project or a build, with its clips and pose features.
  AuthorModel* author = session.author();
  if (author) {
    // The project's clips are inputs too.
    const Project& project = author->project();
    inputs.push_back(project.skeleton);
    for (const ProjectClip& c : project.clips) {
      inputs.push_back(c.path);
      inputs.push_back(c.asf);
    }
    if (auto refused = refuse_outputs(script)) return *refused;
  } else if (mode == ViewerMode::kAuthor) {
    return fail(files[0] +
                ": author mode needs a project (.fgproj) or motion files, not a compiled asset");
  }
  WindowOptions window;
  window.width = width;
  window.height = height;
  window.frames = frames;
  window.script = std::move(script);
  window.script_file = script_file;
  window.screenshot = shot;
  window.report = report_file;
  window.crowd = crowd;
  window.mode = mode;
  return run_window(session, window);
}
