// `fatgraph distance IN...`: the pose distance matrix of the given clips
// (Kovar et al. 2002, RMS point distance over the character's height), as a
// heat map, a CSV, or a summary.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <utility>

#include "cli_common.h"
#include "fatgraph/core/atomic_file.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/io/motion_files.h"
#include "fatgraph/offline/distance_matrix.h"
#include "fatgraph/offline/heatmap.h"
#include "fatgraph/offline/pose_features.h"
#include "progress_bar.h"

namespace fg::cli {

Command add_distance_command(CLI::App& root) {
  struct Args {
    std::vector<std::string> files;
    std::optional<int> window;  // unset: a third of a second
    std::string png, csv;
    int png_size = 1024;
    bool json = false, quiet = false;
    int threads = 0;
    ImportArgs import;
  };
  auto args = std::make_shared<Args>();
  args->import.fps = 30.0;  // the working rate: windows and thresholds assume it
  CLI::App* app = root.add_subcommand(
      "distance",
      "Pose distance matrix (RMS point distance / height, Kovar et al. 2002) of one or more clips");
  app->add_option("files", args->files,
                  "Motion files (.bvh, .amc, .fbx, .gltf, .glb or .dae; FILE:TAKE for one take) or folders of them; one corpus, pairs across clips "
                  "included")
      ->required();
  app->add_option("--window", args->window,
                  "Frames per window (default: round(fps / 3), 10 at 30 fps)")
      ->check(count_in(1, kMaxWindowFrames));
  app->add_option("--png", args->png, "Write the matrix as a heat-map PNG");
  app->add_option("--png-size", args->png_size,
                  "Largest PNG side in pixels (frames are averaged above it)")
      ->check(count_in(16, 16384))
      ->default_val(1024);
  app->add_option("--csv", args->csv, "Write the matrix as CSV (at most 20000 frames)");
  add_import_options(*app, args->import);
  app->get_option("--fps")->default_val(30.0)->description(
      "Resample to this frame rate (default 30, the working rate)");
  add_threads_option(*app, args->threads);
  app->add_flag("--json", args->json, "Print a JSON summary");
  app->add_flag("--quiet", args->quiet, "No progress line");
  return {app, [args]() -> int {
            auto expanded = motion_files_of(args->files);
            if (!expanded) return fail(expanded.error());
            args->files = std::move(*expanded);
            std::vector<std::string> inputs = args->files;
            inputs.push_back(args->import.asf);
            if (int refused = refuse_output_over_inputs("--csv", args->csv, inputs)) return refused;
            if (int refused = refuse_output_over_inputs("--png", args->png, inputs)) return refused;
            std::vector<ImportedMotion> clips;
            for (const auto& f : args->files) {
              auto m = load(f, args->import);
              if (!m) return fail(m.error());
              clips.push_back(std::move(*m));
            }
            std::vector<const Motion*> motions;
            for (const auto& c : clips) motions.push_back(&c.motion);
            PoseFeatureOptions po;
            po.window = args->window;
            auto pf = PoseFeatures::build(motions, po);
            if (!pf) return fail(pf.error());
            const int n = pf->frame_count();
            if (!args->csv.empty() && n > kMaxFullMatrixFrames)
              return fail("--csv: " + std::to_string(n) +
                          " frames is too many for a CSV matrix (at most " +
                          std::to_string(kMaxFullMatrixFrames) + "); use --png or fewer clips");

            std::unique_ptr<DistanceImage> image;
            if (!args->png.empty()) image = std::make_unique<DistanceImage>(n, args->png_size);
            double sum = 0.0, max_d = 0.0;
            WorkerPool pool(args->threads);
            DistanceRunOptions run;
            run.pool = &pool;
            run.progress = terminal_progress("distance", args->quiet || args->json);
            const auto t0 = std::chrono::steady_clock::now();
            auto compute = [&](std::ostream* csv) -> Status {
              std::string line;
              return for_each_distance_block(
                  *pf,
                  [&](const DistanceBlock& b) {
                    if (image) image->add(b);
                    for (int r = 0; r < b.row_count; ++r) {
                      const float* row = b.values + static_cast<std::size_t>(r) * b.stride;
                      for (int c = 0; c < b.col_count; ++c) {
                        sum += row[c];
                        max_d = std::max(max_d, static_cast<double>(row[c]));
                      }
                      if (!csv) continue;
                      line.clear();
                      char buf[32];
                      for (int c = 0; c < b.col_count; ++c) {
                        if (c) line.push_back(',');
                        const auto res = std::to_chars(buf, buf + sizeof buf, row[c]);
                        line.append(buf, res.ptr);
                      }
                      line.push_back('\n');
                      csv->write(line.data(), static_cast<std::streamsize>(line.size()));
                    }
                  },
                  run);
            };
            if (!args->csv.empty()) {
              Status inner = Ok{};
              auto written = write_file_atomically(args->csv, [&](std::ostream& out) -> Status {
                inner = compute(&out);
                return inner;
              });
              if (!written) return fail(written.error());
            } else {
              auto st = compute(nullptr);
              if (!st) return fail(st.error());
            }
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (image) {
              std::vector<ClipLabel> labels;
              for (std::size_t c = 0; c < clips.size(); ++c)
                labels.push_back({motion_input_name(args->files[c]),
                                  clips[c].motion.frame_count});
              auto st = image->write_picture(args->png, labels, 1.0 / pf->frame_time());
              if (!st) return fail(st.error());
            }
            const double pairs = static_cast<double>(n) * n;
            const double mean = sum / pairs;
            if (args->json) {
              nlohmann::json files = nlohmann::json::array();
              for (int c = 0; c < pf->clip_count(); ++c)
                files.push_back({{"file", args->files[static_cast<std::size_t>(c)]},
                                 {"first_frame", pf->clip_first(c)},
                                 {"frames", pf->clip_first(c + 1) - pf->clip_first(c)}});
              nlohmann::json j{{"frames", n},
                               {"clips", files},
                               {"fps", 1.0 / pf->frame_time()},
                               {"window", pf->window()},
                               {"joints_used", pf->used_joint_count()},
                               {"height_m", pf->height()},
                               {"seconds", seconds},
                               {"pairs_per_s", pairs / seconds},
                               {"mean_distance", mean},
                               {"max_distance", max_d}};
              if (!args->png.empty()) j["png"] = args->png;
              if (!args->csv.empty()) j["csv"] = args->csv;
              print_json(j);
            } else {
              std::cout << n << " frames in " << pf->clip_count() << " clip(s) at "
                        << 1.0 / pf->frame_time() << " fps, window " << pf->window() << " frames, "
                        << pf->used_joint_count() << " joints, height " << pf->height() << " m\n"
                        << "  matrix:   " << seconds << " s (" << pairs / seconds / 1e6
                        << " M pairs/s)\n"
                        << "  distance: mean " << mean << ", max " << max_d << " (RMS / height)\n";
              if (!args->png.empty()) std::cout << "  wrote " << args->png << "\n";
              if (!args->csv.empty()) std::cout << "  wrote " << args->csv << "\n";
            }
            return 0;
          }};
}

}  // namespace fg::cli
