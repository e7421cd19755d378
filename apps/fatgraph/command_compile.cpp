// `fatgraph compile NAME.fgproj -o NAME.fg`: the run-time asset of a project.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli_common.h"
#include "command_runtime.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/runtime/asset_file.h"

namespace fg::cli {

Command add_compile_command(CLI::App& root) {
  struct Args {
    std::string project, output;
    std::optional<double> fps;
    double heading_smoothing = kDefaultHeadingSmoothing;
    bool json = false, quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand("compile", "Compile a project into a run-time asset (.fg)");
  app->add_option("project", args->project, "Project file (.fgproj)")->required();
  app->add_option("-o,--output", args->output, "Asset file to write (.fg)")->required();
  app->add_option("--fps", args->fps, "Working rate of the asset (default: the project's)")
      ->check(number_in(kMinAssetFps, kMaxAssetFps, "a frame rate"));
  app->add_option("--heading-smoothing", args->heading_smoothing,
                  "Seconds over which each clip's facing is smoothed into the heading (default " +
                      decimal_text(kDefaultHeadingSmoothing) + "; 0 = each frame's own facing)")
      ->check(number_in(0.0, kMaxHeadingSmoothing, "a duration in seconds"));
  app->add_flag("--json", args->json, "Print a JSON summary");
  app->add_flag("--quiet", args->quiet, "No progress line");
  return {
      app, [args]() -> int {
        const auto t0 = std::chrono::steady_clock::now();
        std::error_code ec;
        if (int refused = refuse_output_over_inputs("-o", args->output, {args->project}))
          return refused;
        auto project = load_project(args->project);
        if (!project) return fail(project.error());
        // A source clip too (the project names them; it is read first).
        if (int refused = refuse_output_over_inputs("-o", args->output,
                                                    project_inputs(args->project, *project)))
          return refused;
        CompileOptions options;
        options.fps = args->fps;
        options.heading_smoothing = args->heading_smoothing;
        options.progress = terminal_progress("compile", args->quiet);
        CompileReport report;
        auto asset = compile_loaded_project(*project, args->project, options, &report,
                                            terminal_progress("import", args->quiet));
        if (!asset) return fail(asset.error());
        if (Status s = rt::save_asset(args->output, *asset); !s) return fail(s.error());
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        nlohmann::json j = asset_summary(*asset);
        j["asset"] = args->output;
        j["bytes"] = std::filesystem::file_size(args->output, ec);
        j["seconds"] = seconds;
        j["hubs_dropped"] = report.hubs_dropped;
        j["fat_edges_dropped"] = report.fat_edges_dropped;
        j["segments_dropped"] = report.segments_dropped;
        j["heading_axis"] = {report.heading_axis.x, report.heading_axis.y, report.heading_axis.z};
        j["parameter_spaces"] = nlohmann::json::array();
        for (const rt::ParameterSpace& s : asset->parameter_spaces())
          j["parameter_spaces"].push_back(parameter_space_json(*asset, s));
        if (args->json) {
          print_json(j);
          return 0;
        }
        std::cout << args->output << ": " << asset->hubs().size() << " hubs, "
                  << asset->fat_edges().size() << " fat edges, " << asset->segments().size()
                  << " segments, " << asset->frame_count() << " frames at " << asset->fps()
                  << " fps, " << j["bytes"] << " bytes (" << seconds << " s)\n";
        if (report.fat_edges_dropped > 0)
          std::cout << "  dropped " << report.hubs_dropped << " hubs and "
                    << report.fat_edges_dropped << " fat edges (" << report.segments_dropped
                    << " segments) outside the largest strongly connected part of the graph\n";
        for (std::size_t k = 0; k < asset->fat_edges().size(); ++k) {
          const rt::FatEdge& e = asset->fat_edges()[k];
          std::cout << "  fat edge " << k << " '" << e.name << "': hub " << e.from_hub << " -> hub "
                    << e.to_hub << ", " << e.member_count << " segments";
          if (const rt::ParameterSpace* s = rt::find_parameter_space(*asset, static_cast<int>(k))) {
            int reachable = 0;
            for (int g = 0; g < s->grid * s->grid; ++g)
              reachable +=
                  asset->grid_points()[static_cast<std::size_t>(s->first_point + g)].kind == 0;
            std::cout << "; 2D space: "
                      << asset->skeleton().names[static_cast<std::size_t>(s->joint)]
                      << " at reference frame " << s->time << ", " << reachable << " of "
                      << s->grid * s->grid << " grid points reachable";
          }
          std::cout << "\n";
        }
        for (const auto& leg : j["legs"])
          std::cout << "  leg " << leg["hip"].get<std::string>() << " > "
                    << leg["knee"].get<std::string>() << " > " << leg["ankle"].get<std::string>()
                    << " > " << leg["contact"].get<std::string>() << ": planted "
                    << std::lround(100.0 * leg["planted_share"].get<double>())
                    << "% of the frames (foot locking)\n";
        if (j["legs"].empty())
          std::cout << "  no legs found: characters play without foot locking\n";
        return 0;
      }};
}

nlohmann::json asset_summary(const rt::Asset& a) {
  nlohmann::json j;
  j["fps"] = a.fps();
  j["joints"] = a.joint_count();
  j["frames"] = a.frame_count();
  j["segments"] = a.segments().size();
  j["hubs"] = nlohmann::json::array();
  for (const rt::Hub& h : a.hubs())
    j["hubs"].push_back({{"name", h.name}, {"out_edges", h.out_edges}});
  j["fat_edges"] = nlohmann::json::array();
  for (std::size_t k = 0; k < a.fat_edges().size(); ++k) {
    const rt::FatEdge& e = a.fat_edges()[k];
    int shortest = 1 << 30, longest = 0;
    for (const rt::Member& m : a.edge_members(static_cast<int>(k))) {
      shortest =
          std::min(shortest,
                   static_cast<int>(a.segments()[static_cast<std::size_t>(m.segment)].frame_count));
      longest = std::max(
          longest, static_cast<int>(a.segments()[static_cast<std::size_t>(m.segment)].frame_count));
    }
    j["fat_edges"].push_back({{"name", e.name},
                              {"from", e.from_hub},
                              {"to", e.to_hub},
                              {"members", e.member_count},
                              {"reference", e.reference},
                              {"frames_min", shortest},
                              {"frames_max", longest}});
  }
  // The legs foot locking plants, and the share of frames each is planted.
  j["legs"] = nlohmann::json::array();
  const auto name = [&](int joint) { return a.skeleton().names[static_cast<std::size_t>(joint)]; };
  for (std::size_t l = 0; l < a.legs().size(); ++l) {
    const rt::Leg& g = a.legs()[l];
    long planted = 0;
    for (std::size_t f = l; f < a.contacts().size(); f += a.legs().size())
      planted += a.contacts()[f];
    j["legs"].push_back(
        {{"hip", name(g.hip)},
         {"knee", name(g.knee)},
         {"ankle", name(g.ankle)},
         {"contact", name(g.contact)},
         {"planted_share",
          a.frame_count() > 0 ? static_cast<double>(planted) / a.frame_count() : 0.0}});
  }
  return j;
}

}  // namespace fg::cli
