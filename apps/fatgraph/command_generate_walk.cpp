// `fatgraph generate-walk -o DIR [--steps N] [--seed S] [--fps F] [--clips K]
// [--json]`: K synthetic walking clips, DIR/walk_<S>_<k>.bvh, clip k made
// with seed S + k, and DIR/ground_truth.json with their heel strikes and
// cycles. Every file is written atomically; ground_truth.json last, so its
// presence means the corpus is complete.
#include "command_generate_walk.h"

#include <filesystem>
#include <iostream>
#include <memory>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/core/body_scale.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/synthetic_walk.h"

namespace fg::cli {

namespace {

nlohmann::json clip_json(const std::string& file, const SyntheticWalkOptions& o,
                         const SyntheticWalk& w) {
  nlohmann::json strikes = nlohmann::json::array();
  for (const SyntheticHeelStrike& h : w.heel_strikes)
    strikes.push_back({{"foot", h.left ? "left" : "right"},
                       {"frame", h.frame},
                       {"time", h.time},
                       {"foot_flat_time", h.foot_flat_time},
                       {"toe_off_time", h.toe_off_time},
                       {"step_length_m", h.step_length},
                       {"turn_deg", h.turn_deg}});
  nlohmann::json cycles = nlohmann::json::array();
  for (std::size_t c = 0; c + 1 < w.left_heel_strikes.size(); ++c)
    cycles.push_back({w.left_heel_strikes[c], w.left_heel_strikes[c + 1]});
  return {{"file", file},
          {"seed", o.seed},
          {"steps", o.steps},
          {"fps", o.fps},
          {"frames", w.motion.frame_count},
          {"joints", w.motion.joint_count()},
          {"height_m", measure_height(w.motion)},
          {"cadence_steps_per_s", w.cadence},
          {"distance_m", w.distance},
          {"full_cycles", w.full_cycles},
          {"cycles", cycles},
          {"left_heel_strikes", w.left_heel_strikes},
          {"right_heel_strikes", w.right_heel_strikes},
          {"heel_strikes", strikes}};
}

}  // namespace

Command add_generate_walk_command(CLI::App& root) {
  struct Args {
    std::string dir;
    int steps = 20;
    std::uint64_t seed = 1;
    double fps = 30.0;
    int clips = 4;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "generate-walk",
      "Write a synthetic random-walking corpus (BVH, metres) with its ground truth");
  app->add_option("-o,--output", args->dir, "Folder to write (created if missing)")->required();
  app->add_option("--steps", args->steps,
                  "Steps per clip, heel strike to heel strike (2 steps = 1 gait cycle)")
      ->default_val(20)
      ->check(whole_number());
  app->add_option("--seed", args->seed, "Random seed; clip k uses seed + k")
      ->default_val(1)
      ->check(seed_number());  // "-1" would wrap to 18446744073709551615
  app->add_option("--fps", args->fps, "Frame rate")
      ->default_val(30.0)
      ->check(positive_number(kMaxFps, "a frame rate"));
  app->add_option("--clips", args->clips, "Number of clips")
      ->default_val(4)
      ->check(count_in(1, 1000));
  app->add_flag("--json", args->json, "Print the ground truth as JSON");
  return {app, [args]() -> int {
            namespace fs = std::filesystem;
            SyntheticWalkOptions o;
            o.steps = args->steps;
            o.fps = args->fps;
            // Check the options once before creating anything.
            if (auto s = validate_synthetic_walk_options(o); !s) return fail(s.error().message);
            std::error_code ec;
            fs::create_directories(args->dir, ec);
            if (ec || !fs::is_directory(args->dir))
              return fail(args->dir + ": cannot create folder" +
                          (ec ? ": " + ec.message() : std::string()));
            nlohmann::json truth{{"format", "fatgraph synthetic walk ground truth"},
                                 {"version", 1},
                                 {"units", "metres, Y up"},
                                 {"steps_note",
                                  "frame 0 is a right heel strike; full cycles run between "
                                  "consecutive left heel strikes"},
                                 {"clips", nlohmann::json::array()}};
            for (int k = 0; k < args->clips; ++k) {
              o.seed = args->seed + static_cast<std::uint64_t>(k);
              auto walk = generate_synthetic_walk(o);
              if (!walk) return fail(walk.error().message);
              const std::string name =
                  "walk_" + std::to_string(args->seed) + "_" + std::to_string(k) + ".bvh";
              if (auto s = save_bvh((fs::path(args->dir) / name).string(), walk->motion); !s)
                return fail(s.error());
              truth["clips"].push_back(clip_json(name, o, *walk));
            }
            const std::string truth_path = (fs::path(args->dir) / "ground_truth.json").string();
            const auto written =
                write_file_atomically(truth_path, [&](std::ostream& out) -> Status {
                  out << truth.dump(2) << "\n";
                  return Ok{};
                });
            if (!written) return fail(written.error());
            if (args->json) print_json(truth);
            return 0;
          }};
}

}  // namespace fg::cli
