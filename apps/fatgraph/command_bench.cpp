// `fatgraph bench parse`: BVH parsing speed in MB/s, against a baseline
// measured in the same run (splitting the same text into numbers with
// strtod), so the ratio means something on a shared, noisy machine.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "cli_common.h"
#include "fatgraph/core/atomic_file.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"

namespace fg::cli {

namespace {

namespace fs = std::filesystem;

// The largest .bvh under the mocap folder, if there is one.
std::string largest_bvh(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return {};
  std::string best;
  std::uintmax_t best_size = 0;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec) || it->path().extension() != ".bvh") continue;
    const auto size = it->file_size(ec);
    if (size > best_size) {
      best_size = size;
      best = it->path().string();
    }
  }
  return best;
}

template <typename F>
double best_seconds(int repeats, F&& f) {
  double best = 1e300;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

CLI::App& add_bench_group(CLI::App& root) {
  CLI::App* bench = root.add_subcommand("bench", "Measure speed against a same-run baseline");
  bench->require_subcommand(1);
  return *bench;
}

Command add_bench_parse_command(CLI::App& bench) {
  struct Args {
    std::string file;
    int repeats = 10;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = bench.add_subcommand(
      "parse", "BVH parse speed (MB/s) of a file, by default the largest in ../shared/mocap");
  app->add_option("--file", args->file,
                  "BVH file to parse (default: largest under ../shared/mocap, else synthetic)");
  app->add_option("--repeats", args->repeats, "Timed repetitions (the best is reported)")
      ->check(count_in(1, 1000));
  app->add_flag("--json", args->json, "Print JSON");
  return {app, [args]() -> int {
            std::string name = args->file;
            if (name.empty()) {
              const char* env = std::getenv("FATGRAPH_MOCAP_DIR");
              name = largest_bvh(env ? fs::path(env) : fs::path("../shared/mocap"));
            }
            std::string text;
            if (name.empty()) {
              // About the size of the CMU files: 37 s at 120 fps, in cm.
              name = "<synthetic walk, 37 s at 120 fps>";
              std::ostringstream out;
              write_bvh(out, synthetic_bench_clip(37.0, 120.0), {.unit_scale = 100.0});
              text = out.str();
            } else {
              // A regular file within the readers' own limit: not a folder or an endless stream.
              auto read = read_regular_file(name, 1ull << 31);
              if (!read) return fail(read.error());
              text = std::move(*read);
            }
            int frames = 0;
            std::string failure;
            const double parse_s = best_seconds(args->repeats, [&] {
              auto m = parse_bvh(text, name);
              if (m)
                frames = m->frame_count;
              else
                failure = m.error().to_string();
            });
            if (!failure.empty()) return fail(failure);
            // Baseline: strtod over every whitespace-separated token; the
            // least any text parser of these files must do.
            double sink = 0.0;
            const double baseline_s = best_seconds(args->repeats, [&] {
              const char* p = text.c_str();
              const char* end = p + text.size();
              while (p < end) {
                char* next = nullptr;
                const double v = std::strtod(p, &next);
                if (next == p) {
                  ++p;
                } else {
                  sink += v;
                  p = next;
                }
              }
            });
            const double mb = static_cast<double>(text.size()) / 1e6;
            if (args->json) {
              print_json({{"file", name},
                          {"bytes", text.size()},
                          {"frames", frames},
                          {"seconds", parse_s},
                          {"mb_per_s", mb / parse_s},
                          {"baseline_strtod_seconds", baseline_s},
                          {"ratio_to_baseline", parse_s / baseline_s},
                          {"checksum", sink}});
            } else {
              std::cout << name << ": " << mb << " MB, " << frames << " frames\n"
                        << "  parse:    " << parse_s * 1e3 << " ms  (" << mb / parse_s << " MB/s)\n"
                        << "  baseline: " << baseline_s * 1e3
                        << " ms  (strtod over the same text)\n"
                        << "  ratio:    " << parse_s / baseline_s << "x the baseline\n";
            }
            return 0;
          }};
}

}  // namespace fg::cli
