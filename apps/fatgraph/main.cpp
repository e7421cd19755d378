// fatgraph: command-line tools for building interactive characters from
// motion capture (Shin & Oh, "Fat Graphs").
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "cli_common.h"
#include "command_build.h"
#include "command_edit.h"
#include "command_generate_walk.h"
#include "command_runtime.h"
#include "fatgraph/core/version.h"

int main(int argc, char** argv) {
  CLI::App app{"fatgraph: motion capture to an interactive character (Fat Graphs)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "fatgraph " FG_VERSION_STRING);
  CLI::App& bench = fg::cli::add_bench_group(app);
  std::vector<fg::cli::Command> commands{
      fg::cli::add_info_command(app),
      fg::cli::add_convert_command(app),
      fg::cli::add_positions_command(app),
      fg::cli::add_bench_parse_command(bench),
      fg::cli::add_distance_command(app),
      fg::cli::add_bench_distance_command(bench),
      fg::cli::add_generate_walk_command(app),
      fg::cli::add_build_command(app),
      fg::cli::add_report_command(app),
      fg::cli::add_edit_command(app),
      fg::cli::add_compile_command(app),
      fg::cli::add_synth_command(app),
      fg::cli::add_evaluate_command(app),
      fg::cli::add_bench_runtime_command(bench),
      fg::cli::add_param_command(app),
      fg::cli::add_evaluate_param_command(app),
      fg::cli::add_demo_command(app),
      fg::cli::add_bench_build_command(bench),
      fg::cli::add_bench_quality_command(bench),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error exits 2 with one line.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  // Each failure has its own message where it arises; this only keeps an
  // unforeseen throw from aborting with a core dump.
  try {
    for (auto& c : commands)
      if (c.app->parsed()) {
        fg::cli::set_running_command(c.app);
        return c.run();
      }
  } catch (const std::bad_alloc&) {
    // Not a bug in the input's handling: the machine (or a ulimit) gave
    // less memory than the work needs. Outputs are written atomically, so
    // nothing half-written is left.
    return fg::cli::fail("out of memory: the work needs more memory than this process may use");
  } catch (const std::exception& e) {
    return fg::cli::fail(std::string("unexpected failure: ") + e.what());
  }
  return 2;
}
