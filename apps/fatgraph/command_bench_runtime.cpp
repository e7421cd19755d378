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
#include "fatgraph/offline/synthesize.h"
#include "fatgraph/runtime/asset_file.h"
#include "fatgraph/runtime/crowd.h"

namespace fg::cli {

namespace {

struct Run {
  double seconds = 0.0;
  long char_frames = 0;
  double mean_weights = 0.0;
};

// Sets every fat edge's weights of every character: `k` non-zero (0 = all).
void set_weights(std::span<rt::Character> chars, const rt::Asset& asset, int k,
                 std::uint64_t seed) {
  std::uint64_t rng = seed;
  for (rt::Character& c : chars)
    for (int e = 0; e < static_cast<int>(asset.fat_edges.size()); ++e) {
      const int n = asset.fat_edges[static_cast<std::size_t>(e)].member_count;
      std::vector<float> w(static_cast<std::size_t>(n), 0.0f);
      const int nonzero = k <= 0 ? n : std::min(k, n);
      // A random start, then `nonzero` consecutive members (wrapping).
      rng = rng * 6364136223846793005ull + 1442695040888963407ull;
      const int start = static_cast<int>((rng >> 33) % static_cast<std::uint64_t>(n));
      for (int i = 0; i < nonzero; ++i) {
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
        w[static_cast<std::size_t>((start + i) % n)] =
            0.1f + static_cast<float>((rng >> 40) & 0xffff) / 65536.0f;
      }
      (void)c.set_weights(e, w);
    }
}

Result<Run> run_crowd(const rt::Asset& asset, int characters, int threads, double seconds, int k) {
  std::vector<rt::Character> chars;
  chars.reserve(static_cast<std::size_t>(characters));
  for (int i = 0; i < characters; ++i) {
    rt::CharacterOptions o;
    o.start_heading = static_cast<float>(i) * 0.7f;
    o.start_position = {static_cast<float>(i % 100), 0.0f, static_cast<float>(i / 100)};
    auto c = rt::Character::create(asset, o);
    if (!c) return c.error();
    chars.push_back(std::move(*c));
  }
  set_weights(chars, asset, k, 12345);
  rt::Crowd crowd(std::move(chars), threads);
  const float dt = static_cast<float>(1.0 / asset.fps);
  // Desynchronise: each character a different distance into its edge.
  for (int i = 0; i < 7; ++i) crowd.update(dt * static_cast<float>(i + 1));
  const int frames = std::max(1, static_cast<int>(seconds * asset.fps));
  double weights = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) crowd.update(dt, true);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const rt::Character& c : crowd.characters()) weights += c.active_members();
  return Run{elapsed, static_cast<long>(frames) * characters, weights / characters};
}

// Baseline: per character-frame, copy one stored frame's rotations and run FK.
double run_baseline(const rt::Asset& asset, int characters, double seconds) {
  const int joints = asset.joint_count();
  std::vector<Quat> rot(static_cast<std::size_t>(joints));
  std::vector<Transform> out(static_cast<std::size_t>(joints));
  const int frames = std::max(1, static_cast<int>(seconds * asset.fps));
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f)
    for (int c = 0; c < characters; ++c) {
      const int frame = (f + c * 7) % asset.frame_count();
      for (int j = 0; j < joints; ++j) rot[static_cast<std::size_t>(j)] = asset.rotation(frame, j);
      out[0] = {rot[0], Vec3{}};
      for (int j = 1; j < joints; ++j) {
        const Transform& p =
            out[static_cast<std::size_t>(asset.skeleton.parents[static_cast<std::size_t>(j)])];
        out[static_cast<std::size_t>(j)] = {
            p.rotation * rot[static_cast<std::size_t>(j)],
            transform_point(p, asset.skeleton.offsets[static_cast<std::size_t>(j)])};
      }
      sink += out[static_cast<std::size_t>(joints - 1)].translation.x;
    }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sink == 12345.678) std::cout << "";  // keeps the loop from being optimised away
  return elapsed;
}

}  // namespace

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
      ->check(CLI::Range(1, 1000000));
  app->add_option("--seconds", args->seconds, "Simulated seconds per run (default 5)")
      ->check(CLI::Range(0.01, 3600.0));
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
            const double base = run_baseline(*asset, args->characters, args->seconds);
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
                               {"ns_per_char_frame", 1e9 / per_s_1}}},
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
                      << " ns)\n";
            return 0;
          }};
}

}  // namespace fg::cli
