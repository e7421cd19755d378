// `fatgraph bench distance`: the full N × N distance matrix (streamed in row
// blocks, never stored) against, in the same run, one SGEMM of the
// equivalent shape and the per-pair reference on a sample, scaled up.
//
// The baseline: the matrix needs C, S and Y, N² × 3K multiply-adds for K
// weighted joints (x, y, z each once per joint pair, as in Σ w p·p'); one
// SGEMM of (N × 3K) by (3K × N) does exactly that many, with nothing else.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>

#include "cli_common.h"
#include "distance_reference.h"
#include "fatgraph/core/euler.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/offline/distance_matrix.h"
#include "openblas_loader.h"

namespace fg::cli {

namespace {

namespace fs = std::filesystem;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Peak resident memory of this process so far (VmHWM), in MiB.
double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  return 0.0;
}

// Real clips of one skeleton (the CMU cgspeed files, 31 joints), at 30 fps.
std::vector<Motion> real_clips(const fs::path& dir, std::string& source) {
  std::vector<std::string> files;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (it->is_regular_file(ec) && it->path().extension() == ".bvh" &&
          it->path().parent_path().filename() == "cmu_cgspeed")
        files.push_back(it->path().string());
  std::sort(files.begin(), files.end());
  std::vector<Motion> clips;
  ImportOptions o;
  o.fps = 30.0;
  for (const auto& f : files) {
    auto m = import_motion(f, o);
    if (m && (clips.empty() || m->motion.joint_count() == clips.front().joint_count()))
      clips.push_back(std::move(m->motion));
  }
  if (!clips.empty())
    source = std::to_string(clips.size()) + " CMU cgspeed clips from " + dir.string();
  return clips;
}

}  // namespace

Command add_bench_distance_command(CLI::App& bench) {
  struct Args {
    int frames = 20000;
    int samples = 20000;
    int repeat = 3;
    int threads = 0;
    bool json = false, quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = bench.add_subcommand(
      "distance",
      "Distance matrix time against one same-shape SGEMM and the per-pair reference (same run)");
  app->add_option("--frames", args->frames,
                  "Frames N of the corpus (real clips repeated, else generated)")
      ->check(count_in(64, 1000000))
      ->default_val(20000);
  app->add_option("--samples", args->samples, "Pairs timed with the reference (scaled up to N²)")
      ->check(count_in(100, 10000000))
      ->default_val(20000);
  app->add_option("--repeat", args->repeat,
                  "Times the matrix and the SGEMM are each run, alternately; the best run of "
                  "each is compared (shared machines are noisy)")
      ->check(count_in(1, 100))
      ->default_val(3);
  add_threads_option(*app, args->threads);
  app->get_option("--threads")
      ->description("Threads of the matrix and the SGEMM (default: all cores)");
  app->add_flag("--json", args->json, "Print JSON");
  app->add_flag("--quiet", args->quiet, "No progress line");
  return {app, [args]() -> int {
            const char* env = std::getenv("FATGRAPH_MOCAP_DIR");
            std::string source;
            std::vector<Motion> clips =
                real_clips(env ? fs::path(env) : fs::path("../shared/mocap"), source);
            if (clips.empty()) {
              clips.push_back(synthetic_bench_clip(100.0, 30.0));
              source = "synthetic walk (no ../shared/mocap)";
            }
            // Repeat the clips until N frames; the last one is cut.
            std::vector<Motion> cut;
            cut.reserve(1);  // at most one clip is cut; corpus points into it
            std::vector<const Motion*> corpus;
            int total = 0;
            for (std::size_t k = 0; total < args->frames; k = (k + 1) % clips.size()) {
              const int take = std::min(clips[k].frame_count, args->frames - total);
              if (take < clips[k].frame_count) {
                if (take < 10) break;  // shorter than a window: stop just short of N
                cut.push_back(slice_frames(clips[k], 0, take));
                corpus.push_back(&cut.back());
              } else {
                corpus.push_back(&clips[k]);
              }
              total += take;
            }
            double t = now_s();
            auto pf = PoseFeatures::build(corpus);
            if (!pf) return fail(pf.error());
            const double features_s = now_s() - t;
            const int n = pf->frame_count();
            const int K = pf->used_joint_count();
            WorkerPool pool(args->threads);
            const int threads = pool.size();

            // Reference pairs, sorted by row so that the stream can pick up
            // the fast values as their rows go by.
            std::mt19937 rng(12345);
            std::uniform_int_distribution<int> pick(0, n - 1);
            std::vector<std::pair<int, int>> sample(static_cast<std::size_t>(args->samples));
            for (auto& p : sample) p = {pick(rng), pick(rng)};
            std::sort(sample.begin(), sample.end());
            std::vector<float> fast(sample.size());

            // The matrix, streamed; the first run also picks up the sampled
            // values for the agreement check.
            std::size_t next = 0;
            double checksum = 0.0;
            auto run_matrix = [&](bool first) -> Status {
              DistanceRunOptions run;
              run.pool = &pool;
              run.progress = terminal_progress("distance matrix", args->quiet || args->json);
              return for_each_distance_block(
                  *pf,
                  [&](const DistanceBlock& b) {
                    checksum += b.value(b.row_count - 1, b.col_count - 1);
                    while (first && next < sample.size() &&
                           sample[next].first < b.first_row + b.row_count) {
                      fast[next] = b.value(sample[next].first - b.first_row, sample[next].second);
                      ++next;
                    }
                  },
                  run);
            };

            // One SGEMM of (N × 3K) by (3K × M) on the same features and all
            // cores: M = N when the N × N result fits in 1.6 GB; above that
            // the widest M that does, scaled by N / M (same FLOPs per column).
            const int m = static_cast<int>(std::min<long long>(n, 400000000LL / n));
            std::vector<float> out;
            const float* a = pf->frames().uvt.data();
            auto blas = open_openblas();
            if (!blas) return fail(blas.error());
            auto run_sgemm = [&] {
              if (out.empty()) {
                out.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(m),
                           1.0f);  // touched
                blas->set_num_threads(threads);
                blas->sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, 256, 256, 3 * K, 1.0f, a,
                            3 * K, a, 3 * K, 0.0f, out.data(), 256);  // warm-up: threads started
              }
              const double t0 = now_s();
              blas->sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, n, m, 3 * K, 1.0f, a, 3 * K, a,
                          3 * K, 0.0f, out.data(), m);
              const double s = (now_s() - t0) * static_cast<double>(n) / m;
              checksum += out[out.size() / 2];
              return s;
            };

            // Alternate the two so that a slow spell of the machine hits both.
            std::vector<double> matrix_runs, sgemm_runs;
            double rss_mb = 0.0;
            for (int r = 0; r < args->repeat; ++r) {
              t = now_s();
              auto st = run_matrix(r == 0);
              if (!st) return fail(st.error());
              matrix_runs.push_back(now_s() - t);
              if (r == 0) rss_mb = peak_rss_mb();  // before the SGEMM's own buffer
              sgemm_runs.push_back(run_sgemm());
            }
            std::vector<float>().swap(out);
            const double matrix_s = *std::min_element(matrix_runs.begin(), matrix_runs.end());
            const double sgemm_s = *std::min_element(sgemm_runs.begin(), sgemm_runs.end());

            // The reference on the sample, and the largest disagreement.
            double max_err = 0.0, ref_sum = 0.0;
            t = now_s();
            for (std::size_t k = 0; k < sample.size(); ++k) {
              const double ref = reference_distance(*pf, sample[k].first, sample[k].second);
              ref_sum += ref;
              max_err = std::max(max_err, std::abs(fast[k] - ref) / std::max(1.0, ref));
            }
            const double pairs = static_cast<double>(n) * n;
            const double reference_s = (now_s() - t) / static_cast<double>(sample.size()) * pairs;

            if (args->json) {
              print_json({{"frames", n},
                          {"source", source},
                          {"window", pf->window()},
                          {"joints_used", K},
                          {"threads", threads},
                          {"features_seconds", features_s},
                          {"seconds", matrix_s},
                          {"pairs_per_s", pairs / matrix_s},
                          {"sgemm_seconds", sgemm_s},
                          {"matrix_runs_seconds", matrix_runs},
                          {"sgemm_runs_seconds", sgemm_runs},
                          {"sgemm_shape", {n, 3 * K, m}},
                          {"ratio_to_sgemm", matrix_s / sgemm_s},
                          {"reference_seconds", reference_s},
                          {"reference_pairs_timed", sample.size()},
                          {"speedup_vs_reference", reference_s / matrix_s},
                          {"max_error_vs_reference", max_err},
                          {"peak_rss_mb", rss_mb},
                          {"checksum", checksum + ref_sum}});
            } else {
              std::cout << n << " frames (" << source << "), window " << pf->window() << ", " << K
                        << " joints, " << threads << " threads, best of " << args->repeat
                        << " runs each\n"
                        << "  matrix:    " << matrix_s << " s  (" << pairs / matrix_s / 1e6
                        << " M pairs/s, streamed)\n"
                        << "  sgemm:     " << sgemm_s << " s  (" << n << " x " << 3 * K << " by "
                        << 3 * K << " x " << m << (m < n ? ", scaled to N columns" : "") << ")\n"
                        << "  ratio:     " << matrix_s / sgemm_s << "x the SGEMM\n"
                        << "  reference: " << reference_s << " s estimated from " << sample.size()
                        << " pairs; fast is " << reference_s / matrix_s << "x faster\n"
                        << "  agreement: max |fast - ref| / max(1, ref) = " << max_err << "\n"
                        << "  peak RSS:  " << rss_mb << " MiB (during the matrix)\n";
            }
            return 0;
          }};
}

}  // namespace fg::cli
