// `fatgraph bench build --hours H`: `fatgraph build` on an H-hour corpus
// (108,000 frames per hour at 30 fps) made from the shared capture, stage by
// stage, with peak memory and, in the same run, the distance matrix alone as
// the baseline (the floor any build on this corpus pays: every frame pair).
//
// The corpus. Clips of one skeleton only go into one build today, so the
// bench takes the largest group of clips of one topology (joint names and
// parents) under the mocap folder, at 30 fps, and repeats it until the
// length is reached. A repeat is turned by a small random angle about the
// vertical axis and played a little faster or slower (resampled), seeded,
// so that no two copies are exactly alike. The clips are written as BVH
// into a folder (kept with --corpus DIR) and built from there by the same
// code `fatgraph build` runs (run_build), so the load stage is real.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>

#include "cli_common.h"
#include "command_build.h"
#include "fatgraph/core/worker_pool.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/io/resample.h"
#include "fatgraph/offline/distance_matrix.h"
#include "progress_bar.h"

namespace fg::cli {

namespace {

namespace fs = std::filesystem;

constexpr double kBenchFps = 30.0;
constexpr int kFramesPerHour = 108000;

// Peak resident memory of this process (getrusage: KiB on Linux), in MiB.
double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// Joint names and parents: what "one skeleton" means for a build today.
std::string topology(const Skeleton& s) {
  std::string key;
  for (int j = 0; j < s.joint_count(); ++j)
    key += s.names[static_cast<std::size_t>(j)] + "<" +
           std::to_string(s.parents[static_cast<std::size_t>(j)]) + ";";
  return key;
}

struct SourceClip {
  std::string path;
  Motion motion;
};

// A repeat: turned by `angle` about +Y around the origin (the root's
// rotation and translation) and played `speed` times as fast.
Motion varied_copy(const Motion& m, float angle, double speed) {
  Motion v = m;
  const Quat q = quat_from_axis_angle({0.0f, 1.0f, 0.0f}, angle);
  for (int f = 0; f < v.frame_count; ++f) {
    Quat& r = v.frame_rotations(f)[0];
    r = normalize(q * r);
    Vec3& t = v.frame_translations(f)[0];
    t = rotate(q, t);
  }
  v.frame_time = m.frame_time / speed;
  return resample(v, kBenchFps);
}

}  // namespace

Command add_bench_build_command(CLI::App& bench) {
  struct Args {
    double hours = 1.0;
    std::string mocap, corpus;
    unsigned seed = 2026;
    bool json = false, quiet = false, no_baseline = false;
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = bench.add_subcommand(
      "build",
      "fatgraph build on an H-hour corpus from the shared capture: seconds per stage, peak memory");
  app->add_option("--hours", args->hours, "Corpus length in hours (108,000 frames each)")
      ->check(positive_number(10.0, "a length in hours"))
      ->default_val(1.0);
  app->add_option("--mocap", args->mocap,
                  "Capture folder (default: FATGRAPH_MOCAP_DIR, else ../shared/mocap)");
  app->add_option("--corpus", args->corpus,
                  "Write the corpus's BVH files into this folder and keep them (default: a "
                  "temporary folder, removed afterwards)");
  app->add_option("--seed", args->seed, "Seed of the repeats' angles and speeds")
      ->default_val(2026)
      ->check(seed_number(UINT32_MAX));
  app->add_flag("--no-baseline", args->no_baseline, "Skip the distance-matrix-only baseline");
  add_threads_option(*app, args->threads);
  app->add_flag("--json", args->json, "Print JSON");
  app->add_flag("--quiet", args->quiet, "No progress bar");
  return {
      app, [args]() -> int {
        const char* env = std::getenv("FATGRAPH_MOCAP_DIR");
        const fs::path dir = !args->mocap.empty() ? fs::path(args->mocap)
                             : env                ? fs::path(env)
                                                  : fs::path("../shared/mocap");
        std::error_code ec;
        if (!fs::is_directory(dir, ec))
          return fail(dir.string() + ": no capture folder (give --mocap DIR)");
        std::vector<std::string> files;
        for (auto it = fs::recursive_directory_iterator(dir, ec);
             !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
          if (it->is_regular_file(ec) && it->path().extension() == ".bvh")
            files.push_back(it->path().string());
        std::sort(files.begin(), files.end());
        if (files.empty()) return fail(dir.string() + ": no .bvh files");

        // The sources, grouped by skeleton; the group with most frames.
        StageReporter prepare(args->quiet || args->json);
        std::map<std::string, std::vector<SourceClip>> groups;
        ImportOptions io;
        io.fps = kBenchFps;
        int unreadable = 0;
        for (std::size_t k = 0; k < files.size(); ++k) {
          prepare.update("read sources", static_cast<double>(k) / static_cast<double>(files.size()),
                         static_cast<double>(files.size()), "files");
          auto m = import_motion(files[k], io);
          if (!m) {
            ++unreadable;
            continue;
          }
          const std::string key = topology(m->motion.skeleton);
          groups[key].push_back({files[k], std::move(m->motion)});
        }
        prepare.finish();
        const std::vector<SourceClip>* best = nullptr;
        long long best_frames = 0;
        for (const auto& [key, clips] : groups) {
          long long n = 0;
          for (const SourceClip& c : clips) n += c.motion.frame_count;
          if (n > best_frames) {
            best_frames = n;
            best = &clips;
          }
        }
        if (!best) return fail(dir.string() + ": no readable .bvh files");
        const int used_sources = static_cast<int>(best->size());
        const int skipped_sources = static_cast<int>(files.size()) - used_sources;

        // The repeats, written as BVH (centimetres, as the sources).
        const fs::path out_dir = !args->corpus.empty()
                                     ? fs::path(args->corpus)
                                     : fs::temp_directory_path() /
                                           ("fatgraph-bench-build-" + std::to_string(::getpid()));
        fs::create_directories(out_dir, ec);
        if (ec) return fail(out_dir.string() + ": cannot create the corpus folder");
        struct Cleanup {
          fs::path dir;
          bool remove;
          ~Cleanup() {
            std::error_code e;
            if (remove) fs::remove_all(dir, e);
          }
        } cleanup{out_dir, args->corpus.empty()};
        const int target = static_cast<int>(std::lround(args->hours * kFramesPerHour));
        std::mt19937 rng(args->seed);
        std::uniform_real_distribution<float> angle(-0.35f, 0.35f);  // about ±20°
        std::uniform_real_distribution<double> speed(0.95, 1.05);
        std::vector<std::string> corpus;
        int frames = 0, copies = 0;
        const auto t_corpus = std::chrono::steady_clock::now();
        for (std::size_t k = 0; frames < target; k = (k + 1) % best->size()) {
          const Motion& src = (*best)[k].motion;
          const bool original = corpus.size() < best->size();
          Motion clip = original ? src : varied_copy(src, angle(rng), speed(rng));
          if (!original) ++copies;
          if (frames + clip.frame_count > target) {
            const int take = target - frames;
            if (take < 30) break;  // under a second: stop just short
            clip = slice_frames(clip, 0, take);
          }
          const std::string name = (out_dir / (std::to_string(corpus.size()) + "_" +
                                               fs::path((*best)[k].path).stem().string() + ".bvh"))
                                       .string();
          if (auto st = save_bvh(name, clip, {.unit_scale = 100.0}); !st) return fail(st.error());
          corpus.push_back(name);
          frames += clip.frame_count;
          prepare.update("write corpus", static_cast<double>(frames) / target,
                         static_cast<double>(target), "frames");
        }
        prepare.finish();
        const double corpus_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t_corpus).count();

        // The build, as `fatgraph build` runs it.
        WorkerPool pool(args->threads);  // the build's and the baseline's
        BuildArgs request;
        request.files = corpus;
        request.import.fps = kBenchFps;
        request.pool = &pool;
        StageReporter reporter(args->quiet || args->json);
        const auto t0 = std::chrono::steady_clock::now();
        auto built = run_build(request, reporter);
        if (!built) return fail(built.error());
        const double build_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rss_mib = peak_rss_mib();
        std::size_t blendable = 0;
        for (const FatEdge& fe : built->project.graph.fat_edges)
          blendable += fe.members.size() >= 2 ? 1 : 0;

        // Baseline: the full distance matrix alone, streamed and dropped.
        double baseline_s = 0.0;
        if (!args->no_baseline) {
          StageReporter base(args->quiet || args->json);
          DistanceRunOptions run;
          run.pool = &pool;
          run.progress = base.stage("baseline: distance matrix only",
                                    static_cast<double>(built->features.frame_count()), "rows");
          double sink = 0.0;
          const auto tb = std::chrono::steady_clock::now();
          auto st = for_each_distance_block(
              built->features, [&](const DistanceBlock& b) { sink += b.value(0, b.col_count - 1); },
              run);
          baseline_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
          base.finish();
          if (!st) return fail(st.error());
          if (sink < 0.0) std::cerr << "";  // keeps the stream from being dropped
        }

        nlohmann::json j;
        j["hours"] = args->hours;
        j["frames"] = built->features.frame_count();
        j["clips"] = corpus.size();
        j["source_clips_used"] = used_sources;
        j["source_clips_skipped"] = skipped_sources;
        j["source_clips_unreadable"] = unreadable;
        j["source_skeleton_joints"] = best->front().motion.joint_count();
        j["source_group_example"] = best->front().path;
        j["varied_copies"] = copies;
        j["corpus_seconds"] = corpus_s;
        j["seconds"] = build_s;
        j["stage_seconds"] = reporter.stage_seconds();
        j["peak_rss_mib"] = rss_mib;
        j["hubs"] = built->project.graph.hubs.size();
        j["edges"] = built->project.graph.edges.size();
        j["fat_edges"] = built->project.graph.fat_edges.size();
        j["fat_edges_blendable"] = blendable;
        j["threads"] = pool.size();
        j["cpu"] = cpu_model_name();
        if (!args->no_baseline) {
          j["baseline_matrix_seconds"] = baseline_s;
          j["ratio_to_baseline"] = build_s / baseline_s;
        }
        if (args->json) {
          print_json(j);
          return 0;
        }
        std::cout << j["frames"] << " frames (" << args->hours << " h at 30 fps) in "
                  << corpus.size() << " clips: " << used_sources
                  << " source clips of one skeleton (" << j["source_skeleton_joints"]
                  << " joints, e.g. " << best->front().path << "), " << skipped_sources
                  << " of other skeletons skipped, " << copies
                  << " turned and time-scaled repeats\n"
                  << "  build:      " << build_s << " s, peak RSS " << rss_mib << " MiB, "
                  << j["cpu"].get<std::string>() << ", " << j["threads"] << " threads\n";
        for (const auto& [stage, s] : j["stage_seconds"].items())
          std::cout << "    " << stage << ": " << s.get<double>() << " s\n";
        std::cout << "  graph:      " << j["hubs"] << " hubs, " << j["edges"] << " edges, "
                  << j["fat_edges"] << " fat edges (" << blendable << " of 2+ segments)\n";
        if (!args->no_baseline)
          std::cout << "  baseline:   " << baseline_s
                    << " s for the distance matrix alone; the build is " << build_s / baseline_s
                    << "x that\n";
        return 0;
      }};
}

}  // namespace fg::cli
