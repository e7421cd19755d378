// Running the real viewer window under xvfb-run from a test: one place for
// the command line, the log and the two reasons a test skips instead of
// failing (no xvfb-run; no OpenGL 3.3 under it).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace fg::test {

inline bool have_xvfb_run() { return std::system("command -v xvfb-run >/dev/null 2>&1") == 0; }

struct ViewerRun {
  int status = 0;
  std::string log;  // stdout and stderr
  // The window could not be made (Mesa without OpenGL 3.3): skip, not fail.
  bool no_opengl() const {
    return status != 0 && log.find("cannot create an OpenGL") != std::string::npos;
  }
};

// `fatgraph-viewer FILE ARGS` in a 1280x720 virtual screen; `args` is
// already quoted for the shell; the output goes to `log_file`.
inline ViewerRun run_viewer_under_xvfb(const std::string& file, const std::string& args,
                                       const std::filesystem::path& log_file) {
  const std::string cmd = "xvfb-run -a -s '-screen 0 1280x720x24' '" FATGRAPH_VIEWER "' '" + file +
                          "' " + args + " > '" + log_file.string() + "' 2>&1";
  ViewerRun run;
  run.status = std::system(cmd.c_str());
  std::ifstream log(log_file);
  run.log.assign(std::istreambuf_iterator<char>(log), std::istreambuf_iterator<char>());
  return run;
}

}  // namespace fg::test
