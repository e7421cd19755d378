// `fatgraph param` (build one fat edge's parameter space, save its settings
// in the project, draw it) and `fatgraph evaluate-param` (how precisely a
// compiled asset's grid reaches targets).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "command_runtime.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/parameter_picture.h"
#include "fatgraph/offline/parameter_settings.h"
#include "fatgraph/offline/parameterize.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/runtime/asset_file.h"

namespace fg::cli {

namespace {

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"p95", s.p95}, {"max", s.max}};
}

nlohmann::json vec_json(Vec3 v) { return {v.x, v.y, v.z}; }

// "--edge E": a fat edge's index (0 = the largest) or its name.
int resolve_edge(const rt::Asset& asset, const std::string& edge) {
  return asset.find_fat_edge(edge);
}

}  // namespace

nlohmann::json parameter_space_json(const rt::Asset& a, const rt::ParameterSpace& s) {
  int reachable = 0;
  for (int g = 0; g < s.grid * s.grid; ++g)
    reachable += a.grid_points()[static_cast<std::size_t>(s.first_point + g)].kind == 0;
  return {
      {"reachable_grid_points", reachable},
      {"fat_edge", s.fat_edge},
      {"joint", a.skeleton().names[static_cast<std::size_t>(s.joint)]},
      {"time", s.time},
      {"seconds", s.time / a.fps()},
      {"grid", s.grid},
      {"residual", s.residual},
      {"residual_over_height", s.residual / a.height()},
      {"origin", vec_json(s.origin)},
      {"axis_u", vec_json(s.axis_u)},
      {"axis_v", vec_json(s.axis_v)},
      {"normal", vec_json(s.normal)},
      {"extent", {{"u_min", s.u_min}, {"u_max", s.u_max}, {"v_min", s.v_min}, {"v_max", s.v_max}}},
      {"hull_points", s.hull_count}};
}

Command add_param_command(CLI::App& root) {
  struct Args {
    std::string project, edge = "0", joint, png, svg;
    double time = -1.0;
    int samples = kDefaultParameterSamples, grid = kDefaultParameterGrid;
    std::uint64_t seed = 1;
    bool json = false, quiet = false, extrapolate = false;
    double bound = kDefaultExtrapolationBound;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "param", "Build a fat edge's 2D parameter space, keep its settings in the project, draw it");
  app->add_option("project", args->project, "Project file (.fgproj), updated in place")->required();
  app->add_option("--edge", args->edge, "Fat edge: index (0 = the largest) or name (default 0)");
  app->add_option("--joint", args->joint, "Joint of interest (default: chosen automatically)");
  app->add_option("--time", args->time,
                  "Time instance, reference frame at the project's rate (default: automatic)")
      ->check(number_in(0.0, 1e7, "a reference frame"));
  app->add_option(
         "--samples", args->samples,
         "Weight vectors sampled (default " + std::to_string(kDefaultParameterSamples) + ")")
      ->check(count_in(kMinParameterSamples, kMaxParameterSamples));
  app->add_option("--grid", args->grid,
                  "Grid points per side (default " + std::to_string(kDefaultParameterGrid) + ")")
      ->check(count_in(rt::kMinGrid, rt::kMaxGrid));
  app->add_option("--seed", args->seed, "Sampling seed (default 1)")
      ->check(seed_number(static_cast<std::uint64_t>(INT64_MAX)));  // the project keeps it
  app->add_flag("--extrapolate", args->extrapolate,
                "Reach past the members with negative weights where no convex blend reaches");
  app->add_option("--bound", args->bound,
                  "Most negative weight when extrapolating (default " +
                      decimal_text(kDefaultExtrapolationBound) + ")")
      ->check(positive_number(kMaxExtrapolationBound, "a weight bound"));
  app->add_option("--png", args->png, "Draw the parameter space (Figure 4 of the paper) as PNG");
  app->add_option("--svg", args->svg, "The same picture as SVG");
  app->add_flag("--json", args->json, "Print the joint, time, residual, axes and extent as JSON");
  app->add_flag("--quiet", args->quiet, "No progress line");
  return {
      app, [args]() -> int {
        FileStamp stamp;
        auto project = load_project(args->project, &stamp);
        if (!project) return fail(project.error());
        const std::vector<std::string> inputs = project_inputs(args->project, *project);
        if (int refused = refuse_output_over_inputs("--png", args->png, inputs)) return refused;
        if (int refused = refuse_output_over_inputs("--svg", args->svg, inputs)) return refused;
        if (!args->png.empty() && !args->svg.empty() && same_file(args->png, args->svg))
          return refuse_output_over_inputs("--svg", args->svg, {args->png});
        // Compile without parameter spaces: the blender is what is sampled.
        CompileOptions options;
        options.parameterize = false;
        options.progress = terminal_progress("compile", args->quiet);
        CompileReport report;
        auto asset = compile_loaded_project(*project, args->project, options, &report,
                                            terminal_progress("import", args->quiet));
        if (!asset) return fail(asset.error());
        const int edge = resolve_edge(*asset, args->edge);
        if (edge < 0)
          return fail(args->project + ": no fat edge '" + args->edge + "' (give an index 0.." +
                      std::to_string(asset->fat_edges().size() - 1) + " or a name)");
        int project_edge = -1;
        for (std::size_t k = 0; k < report.fat_edge_index.size(); ++k)
          if (report.fat_edge_index[k] == edge) project_edge = static_cast<int>(k);
        ParameterizeOptions o;
        if (!args->joint.empty()) {
          const std::optional<int> j = asset->skeleton().find(args->joint);
          if (!j) return fail(args->project + ": the skeleton has no joint '" + args->joint + "'");
          o.joint = *j;
        }
        o.time = args->time;
        o.samples = args->samples;
        o.grid = args->grid;
        o.seed = args->seed;
        o.extrapolate = args->extrapolate;
        o.extrapolation_bound = args->bound;
        auto p = parameterize_edge(*asset, edge, o);
        if (!p) {
          Error e = p.error();
          e.file = args->project;
          return fail(e);
        }
        Result<rt::Asset> installed = with_parameterization(std::move(*asset), *p, args->project);
        if (!installed) return fail(installed.error());
        asset = std::move(installed);

        // The pictures first: a picture that cannot be written must leave the
        // project as it was (issue 20), and they are written atomically.
        ParameterPictureOptions picture;
        picture.title =
            "fat edge " + std::to_string(edge) +
            (asset->fat_edges()[static_cast<std::size_t>(edge)].name.empty()
                 ? std::string()
                 : " '" + asset->fat_edges()[static_cast<std::size_t>(edge)].name + "'");
        if (!args->png.empty())
          if (Status st = write_parameter_png(args->png, *asset, *p, picture); !st)
            return fail(st.error());
        if (!args->svg.empty())
          if (Status st = write_parameter_svg(args->svg, *asset, *p, picture); !st)
            return fail(st.error());
        // Keep the choices in the project (explicit ones only: automatic
        // stays automatic, so the choice follows later edits).
        ParameterSettings& settings = project->parameterization;
        EdgeParameterSettings s;
        s.fat_edge = project_edge;
        s.joint = args->joint;
        s.time = args->time;
        s.samples = args->samples;
        s.grid = args->grid;
        s.seed = args->seed;
        s.extrapolate = args->extrapolate;
        s.extrapolation_bound = args->bound;
        std::erase_if(settings.edges,
                      [&](const EdgeParameterSettings& x) { return x.fat_edge == project_edge; });
        settings.edges.push_back(s);
        if (Status st = save_project(args->project, *project, &stamp); !st) return fail(st.error());

        nlohmann::json j = parameter_space_json(*asset, p->space);
        j["fat_edge_name"] = asset->fat_edges()[static_cast<std::size_t>(edge)].name;
        j["project_fat_edge"] = project_edge;
        j["locomotion"] = p->locomotion;
        j["automatic_joint"] = p->automatic_joint;
        j["automatic_time"] = p->automatic_time;
        j["samples"] = p->samples.size();
        j["triangles"] = p->triangles.size();
        if (args->json) {
          print_json(j);
          return 0;
        }
        const rt::ParameterSpace& sp = p->space;
        std::cout << args->project << ": fat edge " << edge << ", joint "
                  << j["joint"].get<std::string>() << " at reference frame " << sp.time << " ("
                  << (p->locomotion ? "locomotion" : "spread most") << "), " << p->samples.size()
                  << " samples, " << p->triangles.size() << " triangles, " << sp.grid << "x"
                  << sp.grid << " grid\n  plane residual " << sp.residual << " m ("
                  << 100.0 * sp.residual / asset->height() << "% of height), extent "
                  << sp.u_max - sp.u_min << " x " << sp.v_max - sp.v_min << " m\n";
        return 0;
      }};
}

Command add_evaluate_param_command(CLI::App& root) {
  struct Args {
    std::string asset, edge = "0";
    int targets = 200;
    std::uint64_t seed = 7;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "evaluate-param", "Measure how precisely a fat edge's parameter space reaches targets");
  app->add_option("asset", args->asset, "Compiled asset (.fg)")->required();
  app->add_option("--edge", args->edge, "Fat edge: index (0 = the largest) or name (default 0)");
  app->add_option("--targets", args->targets, "Random targets inside and outside (default 200)")
      ->check(count_in(1, 1000000));
  app->add_option("--seed", args->seed, "Seed of the targets (default 7)")->check(seed_number());
  app->add_flag("--json", args->json, "Print JSON");
  return {
      app, [args]() -> int {
        auto asset = rt::load_asset(args->asset);
        if (!asset) return fail(asset.error());
        const int edge = resolve_edge(*asset, args->edge);
        if (edge < 0)
          return fail(args->asset + ": no fat edge '" + args->edge + "' (give an index 0.." +
                      std::to_string(asset->fat_edges().size() - 1) + " or a name)");
        const rt::ParameterSpace* space = rt::find_parameter_space(*asset, edge);
        if (!space)
          return fail(args->asset + ": fat edge " + std::to_string(edge) +
                      " has no parameter space (it has one member, or the project turned it "
                      "off)");
        auto r = evaluate_parameterization(*asset, edge, args->targets, args->seed);
        if (!r) return fail(Error{args->asset, 0, r.error().message});
        if (r->reachable_grid_points == 0 && !args->json) {
          std::cout << args->asset << ": fat edge " << edge
                    << " has no reachable region (no grid point's blend reaches its point): "
                       "choose another joint or time with 'fatgraph param'\n";
          return 0;
        }
        nlohmann::json j = parameter_space_json(*asset, *space);
        j["height"] = asset->height();
        j["inside"] = stats_json(r->inside);
        j["blended"] = stats_json(r->blended);
        j["extrapolated"] = stats_json(r->extrapolated);
        j["outside_to_target"] = stats_json(r->outside_to_target);
        j["outside_to_clamped"] = stats_json(r->outside_to_clamped);
        j["outside_distance_mean"] = r->outside_distance_mean;
        if (args->json) {
          print_json(j);
          return 0;
        }
        auto pct = [](double x) { return std::to_string(100.0 * x).substr(0, 5) + "%"; };
        std::cout << args->asset << ": fat edge " << edge << ", joint "
                  << j["joint"].get<std::string>() << " at reference frame " << space->time
                  << "; errors as a fraction of height " << asset->height() << " m\n"
                  << "  inside the reachable region (" << r->inside.count << " targets): mean "
                  << pct(r->inside.mean) << ", p95 " << pct(r->inside.p95) << ", max "
                  << pct(r->inside.max) << "\n"
                  << "  targets reached by random blends (" << r->blended.count
                  << ", in the region): mean " << pct(r->blended.mean) << ", p95 "
                  << pct(r->blended.p95) << ", max " << pct(r->blended.max) << "\n"
                  << (r->extrapolated.count > 0
                          ? "  in cells reached by extrapolation (" +
                                std::to_string(r->extrapolated.count) + " targets): mean " +
                                pct(r->extrapolated.mean) + ", p95 " + pct(r->extrapolated.p95) +
                                ", max " + pct(r->extrapolated.max) + "\n"
                          : std::string())
                  << "  outside (" << r->outside_to_target.count << " targets, "
                  << pct(r->outside_distance_mean)
                  << " from the nearest reachable landing point on average), aimed there: to "
                     "the target mean "
                  << pct(r->outside_to_target.mean) << ", to the aimed point mean "
                  << pct(r->outside_to_clamped.mean) << ", p95 " << pct(r->outside_to_clamped.p95)
                  << ", max " << pct(r->outside_to_clamped.max) << "\n";
        return 0;
      }};
}

}  // namespace fg::cli
