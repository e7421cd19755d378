// `fatgraph bench runtime NAME.fg`: the full per-frame update of a crowd
// (blend, time warp, root motion, hub transitions, forward kinematics), on
// all threads and on one, against a same-run baseline: copying one source
// frame's rotations per character-frame and running forward kinematics on
// it (what playing a single clip without blending costs).
#include <chrono>
#include <fstream>
#include <iostream>
#include <thread>

#include "cli_common.h"
#include "command_runtime.h"
#include "fatgraph/runtime/asset_file.h"
#include "runtime_cost.h"

namespace fg::cli {

Command add_bench_runtime_command(CLI::App& bench) {
  struct Args {
    std::string asset;
    int characters = 1000;
    double seconds = 5.0;
    std::string weights = "8";
    int threads = 0;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app =
      bench.add_subcommand("runtime", "Crowd update speed (character-frames per second)");
  app->add_option("asset", args->asset, "Compiled asset (.fg)")->required();
  app->add_option("--characters", args->characters, "Characters (default 1000)")
      ->check(count_in(1, 1000000));
  app->add_option("--seconds", args->seconds, "Simulated seconds per run (default 5)")
      ->check(number_in(0.01, 3600.0, "a length in seconds"));
  app->add_option("--weights", args->weights,
                  "Non-zero weights per fat edge: a count or 'all' (default 8)");
  add_threads_option(*app, args->threads);
  app->add_flag("--json", args->json, "Print JSON");
  return {app, [args]() -> int {
            auto asset = rt::load_asset(args->asset);
            if (!asset) return fail(asset.error());
            int k = 0;
            if (args->weights != "all") {
              try {
                std::size_t used = 0;
                k = std::stoi(args->weights, &used);
                if (used != args->weights.size() || k < 1) throw std::invalid_argument("");
              } catch (const std::exception&) {
                return fail("--weights: expected a count of at least 1 or 'all', got '" +
                            args->weights.substr(0, 40) + "'");
              }
            }
            const int threads =
                args->threads > 0
                    ? args->threads
                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
            auto all = run_crowd(*asset, args->characters, threads, args->seconds, k);
            if (!all) return fail(all.error());
            auto one = run_crowd(*asset, args->characters, 1, args->seconds, k);
            if (!one) return fail(one.error());
            // What foot locking (on by default) costs: the same on one
            // thread without it.
            rt::CharacterOptions unlocked;
            unlocked.foot_locking = false;
            auto free_feet = run_crowd(*asset, args->characters, 1, args->seconds, k, unlocked);
            if (!free_feet) return fail(free_feet.error());
            const double free_ns =
                free_feet->seconds * 1e9 / static_cast<double>(free_feet->char_frames);
            const double base = run_copy_fk_baseline(*asset, args->characters, args->seconds);
            const double per_s = static_cast<double>(all->char_frames) / all->seconds;
            const double per_s_1 = static_cast<double>(one->char_frames) / one->seconds;
            const double base_ns = base * 1e9 / static_cast<double>(one->char_frames);
            nlohmann::json j{{"characters", args->characters},
                             {"threads", threads},
                             {"joints", asset->joint_count()},
                             {"mean_nonzero_weights", all->mean_weights},
                             {"char_frames", all->char_frames},
                             {"char_frames_per_s", per_s},
                             {"ns_per_char_frame", 1e9 / per_s},
                             {"one_thread",
                              {{"threads", 1},
                               {"char_frames_per_s", per_s_1},
                               {"ns_per_char_frame", 1e9 / per_s_1},
                               {"ns_per_char_frame_without_foot_locking", free_ns}}},
                             {"baseline_copy_fk_ns_per_char_frame", base_ns},
                             {"one_thread_ratio_to_baseline", (1e9 / per_s_1) / base_ns}};
            if (args->json) {
              print_json(j);
              return 0;
            }
            std::cout << args->characters << " characters, " << asset->joint_count() << " joints, "
                      << all->mean_weights << " non-zero weights on average\n"
                      << "  " << threads << " threads: " << per_s << " character-frames/s ("
                      << 1e9 / per_s << " ns each)\n"
                      << "  1 thread:  " << per_s_1 << " character-frames/s (" << 1e9 / per_s_1
                      << " ns each), " << (1e9 / per_s_1) / base_ns
                      << "x a same-run copy of one frame plus forward kinematics (" << base_ns
                      << " ns)\n"
                      << "  1 thread without foot locking: " << free_ns << " ns each (locking "
                      << (1e9 / per_s_1) / free_ns << "x)\n";
            return 0;
          }};
}

}  // namespace fg::cli
