// `fatgraph demo [FILES... | FOLDER | --generated] [--out DIR] [--quiet]`:
// the whole way from motion capture to a character steered live (issue 11).
// The built-in synthetic walking corpus (no files, or --generated) or the
// given clips are built into a fat graph, parameterized and compiled, then
// fatgraph-viewer opens the project in play mode. Without a display it says
// so and writes the headless outputs instead: a synthesized BVH, the
// timeline and distance pictures and a parameter space's picture.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "cli_common.h"
#include "command_build.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/parameter_picture.h"
#include "fatgraph/offline/parameterize.h"
#include "fatgraph/offline/synthesize.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "fatgraph/runtime/asset_file.h"

extern char** environ;

namespace fg::cli {

namespace {

namespace fs = std::filesystem;

// The corpus scripts/demo has always generated: 4 clips of 24 steps, seed 7.
constexpr int kDemoClips = 4;
constexpr int kDemoSteps = 24;
constexpr std::uint64_t kDemoSeed = 7;

bool has_display() {
  for (const char* name : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* v = std::getenv(name);
    if (v && *v) return true;
  }
  return false;
}

// fatgraph-viewer beside this binary (an install), in the build tree's
// apps/viewer, or on PATH; empty when none.
std::string find_viewer() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const fs::path& p : {self.parent_path() / "fatgraph-viewer",
                              self.parent_path().parent_path() / "viewer" / "fatgraph-viewer"})
      if (::access(p.c_str(), X_OK) == 0) return p.string();
  if (const char* path = std::getenv("PATH")) {
    std::string dirs = path;
    for (std::size_t pos = 0; pos <= dirs.size();) {
      const std::size_t end = std::min(dirs.find(':', pos), dirs.size());
      const fs::path p = fs::path(dirs.substr(pos, end - pos)) / "fatgraph-viewer";
      if (end > pos && ::access(p.c_str(), X_OK) == 0) return p.string();
      pos = end + 1;
    }
  }
  return {};
}

// Runs the viewer and waits for it; its exit status, or -1 when it did not start.
int run_viewer(const std::string& viewer, const std::string& file) {
  std::vector<std::string> args{viewer, file, "--mode", "play"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, viewer.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

Command add_demo_command(CLI::App& root) {
  struct Args {
    std::vector<std::string> inputs;
    std::string out = "out/demo";
    ImportArgs import;
    bool generated = false, quiet = false;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  args->import.fps = 30.0;
  CLI::App* app = root.add_subcommand(
      "demo",
      "Build, parameterize and compile a corpus (the built-in walk by default), then play it "
      "in fatgraph-viewer (without a display: write a synthesized BVH and the pictures)");
  app->add_option("inputs", args->inputs, "Motion files (.bvh, .amc, .fbx, .gltf, .glb, .dae; FILE:TAKE for one take) or folders of them");
  app->add_flag("--generated", args->generated,
                "Use the built-in synthetic walking corpus (the default without files)");
  app->add_option("--out", args->out, "Folder for the project, the asset and the outputs")
      ->default_val("out/demo");
  add_import_options(*app, args->import);
  app->get_option("--fps")->default_val(30.0);
  app->add_flag("--quiet", args->quiet, "No progress lines");
  add_threads_option(*app, args->threads);
  return {
      app, [args]() -> int {
        if (args->generated && !args->inputs.empty())
          return fail("demo: give motion files or --generated, not both");
        auto say = [&](const std::string& line) {
          if (!args->quiet) std::cout << "demo: " << line << std::endl;
        };
        const fs::path out = args->out;
        WorkerPool pool(args->threads);  // the build's and the report's
        std::error_code ec;
        fs::create_directories(out, ec);
        if (ec || !fs::is_directory(out))
          return fail(args->out + ": cannot create the folder" +
                      (ec ? ": " + ec.message() : std::string()));

        // The clips: written by the generator (so the project names
        // files, as any project does), or the user's.
        std::vector<std::string> files;
        if (args->inputs.empty()) {
          say("generating the synthetic walking corpus (" + std::to_string(kDemoClips) +
              " clips of " + std::to_string(kDemoSteps) + " steps) in " + (out / "walk").string());
          fs::create_directories(out / "walk", ec);
          SyntheticWalkOptions o;
          o.steps = kDemoSteps;
          for (int k = 0; k < kDemoClips; ++k) {
            o.seed = kDemoSeed + static_cast<std::uint64_t>(k);
            auto walk = generate_synthetic_walk(o);
            if (!walk) return fail(walk.error().message);
            const fs::path file =
                out / "walk" /
                ("walk_" + std::to_string(kDemoSeed) + "_" + std::to_string(k) + ".bvh");
            if (auto s = save_bvh(file.string(), walk->motion); !s) return fail(s.error());
            files.push_back(file.string());
          }
        } else {
          auto found = motion_files_of(args->inputs);
          if (!found) return fail(found.error());
          files = std::move(*found);
        }

        // Build: the same calls as `fatgraph build`, saved as a project.
        say("building the fat graph of " + std::to_string(files.size()) + " clips");
        BuildArgs request;
        request.files = files;
        request.import = args->import;
        request.pool = &pool;
        StageReporter reporter(args->quiet);
        auto built = run_build(request, reporter);
        if (!built) return fail(built.error());
        for (const std::string& w : built->warnings) std::cerr << "warning: " << w << "\n";
        const FatGraph* graph = &built->project.graph;
        const PoseFeatures* features = &built->features;
        const std::string project_path = (out / "demo.fgproj").string();
        if (auto s = save_project(project_path, built->project); !s) return fail(s.error());
        say(std::to_string(graph->hubs.size()) + " hubs, " +
            std::to_string(graph->fat_edges.size()) + " fat edges: " + project_path);

        // Parameterize and compile: the same calls as `fatgraph compile`.
        say("parameterizing and compiling");
        auto project = load_project(project_path);
        if (!project) return fail(project.error());
        CompileOptions compile;
        compile.progress = terminal_progress("compile", args->quiet);
        auto asset = compile_loaded_project(*project, project_path, compile);
        if (!asset) return fail(asset.error());
        const std::string asset_path = (out / "demo.fg").string();
        if (Status s = rt::save_asset(asset_path, *asset); !s) return fail(s.error());
        say(std::to_string(asset->parameter_spaces().size()) + " parameter spaces: " + asset_path);

        if (has_display()) {
          if (const std::string viewer = find_viewer(); !viewer.empty()) {
            say("opening " + viewer + " in play mode (WASD / arrows / a gamepad steer)");
            const int status = run_viewer(viewer, project_path);
            if (status >= 0) return status;
            std::cerr << "fatgraph demo: " << viewer
                      << " did not start; writing the headless outputs instead\n";
          } else {
            std::cerr << "fatgraph demo: fatgraph-viewer is neither beside fatgraph nor on "
                         "PATH (build with -DFATGRAPH_BUILD_VIEWER=ON); writing the headless "
                         "outputs instead\n";
          }
        } else {
          std::cerr << "fatgraph demo: no display (DISPLAY and WAYLAND_DISPLAY are unset); "
                       "writing the headless outputs to "
                    << args->out << " instead\n";
        }

        // Headless: 30 s played with new weights at every hub, the
        // report's pictures, the largest space's picture.
        SynthesisOptions so;
        so.seconds = 30.0;
        auto played = synthesize(*asset, {}, so);
        if (!played) return fail(played.error());
        const std::string bvh = (out / "demo_synth.bvh").string();
        if (auto s = save_bvh(bvh, played->motion); !s) return fail(s.error());
        say("30 s synthesized: " + bvh);
        const std::string dir = out.string() + "/";
        if (auto s = write_report_pictures(*project, *features, dir, 1600, args->quiet, &pool); !s)
          return fail(s.error());
        say("timeline and distance pictures: " + dir + "timeline.png, " + dir + "distance.png");
        for (int e = 0; e < static_cast<int>(asset->fat_edges().size()); ++e) {
          if (asset->fat_edges()[static_cast<std::size_t>(e)].member_count < 2) continue;
          auto p = parameterize_edge(*asset, e);
          if (!p) return fail(p.error());
          ParameterPictureOptions po;
          po.title = "fat edge " + std::to_string(e);
          const std::string png = dir + "param.png";
          if (auto s = write_parameter_png(png, *asset, *p, po); !s) return fail(s.error());
          say("fat edge " + std::to_string(e) + "'s parameter space: " + png);
          break;  // the largest edge with a space
        }
        return 0;
      }};
}

}  // namespace fg::cli
