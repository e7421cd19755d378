// Google Benchmark for the distance engine on one core: a slab of rows of
// the matrix against an SGEMM of the same slab shape (rows × 3K by 3K × N,
// the multiply-adds of Σ w p·p'), both single-threaded and on the same
// features. CPU time of one thread is steadier than the wall time of the
// all-core `fatgraph bench distance` on a shared machine; the ratio of the
// two benchmarks' times is the engine's cost in SGEMMs.
#include <benchmark/benchmark.h>
#include <cblas.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "fatgraph/io/import.h"
#include "fatgraph/offline/distance_matrix.h"
#include "fatgraph/offline/synthetic_walk.h"

namespace {

namespace fs = std::filesystem;

constexpr int kColumns = 20000;
constexpr int kSlabRows = 1024;

// 20,000 frames at 30 fps: the CMU cgspeed walks and kicks (31 joints, 21
// weighted) repeated, or the synthetic walker (21 joints) without the data.
// Real motion matters: the walker's cycles repeat so exactly that many pairs
// fall under the engine's exact-recompute threshold, which real data never
// does.
const fg::PoseFeatures& features() {
  static const fg::PoseFeatures pf = [] {
    std::vector<fg::Motion> clips;
    const char* env = std::getenv("FATGRAPH_MOCAP_DIR");
    const fs::path dir = fs::path(env ? env : FATGRAPH_MOCAP_DIR);
    std::vector<fs::path> files;
    for (const char* sub : {"walk/cmu_cgspeed", "kicks/cmu_cgspeed"}) {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir / sub, ec))
        if (e.path().extension() == ".bvh") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    fg::ImportOptions io;
    io.fps = 30.0;
    for (const auto& f : files)
      if (auto m = fg::import_motion(f.string(), io)) clips.push_back(std::move(m->motion));
    if (clips.empty()) {
      fg::SyntheticWalkOptions o;
      o.fps = 30.0;
      o.seed = 2026;
      o.steps = kColumns / 16 + 2;
      auto walk = fg::generate_synthetic_walk(o);
      if (!walk) std::abort();
      clips.push_back(std::move(walk->motion));
    }
    std::vector<fg::Motion> corpus;
    std::vector<const fg::Motion*> ptrs;
    corpus.reserve(kColumns);
    for (int total = 0, k = 0; total < kColumns; k = (k + 1) % static_cast<int>(clips.size())) {
      const fg::Motion& c = clips[static_cast<std::size_t>(k)];
      const int take = std::min(c.frame_count, kColumns - total);
      if (take < 16) break;
      corpus.push_back(fg::slice_frames(c, 0, take));
      total += take;
    }
    for (const auto& c : corpus) ptrs.push_back(&c);
    auto f = fg::PoseFeatures::build(ptrs);
    if (!f) std::abort();
    return std::move(*f);
  }();
  return pf;
}

void BM_DistanceSlab(benchmark::State& state) {
  const fg::PoseFeatures& pf = features();
  fg::DistanceRunOptions run;
  run.threads = 1;
  float sink = 0;
  for (auto _ : state) {
    auto st = fg::for_each_distance_block(
        pf, fg::DistanceRegion{0, kSlabRows, 0, pf.frame_count()},
        [&](const fg::DistanceBlock& b) { sink += b.value(0, b.col_count - 1); }, run);
    if (!st) state.SkipWithError("distance failed");
  }
  benchmark::DoNotOptimize(sink);
  state.counters["pairs/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kSlabRows * pf.frame_count(),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DistanceSlab)->Unit(benchmark::kMillisecond);

void BM_SgemmSlabBaseline(benchmark::State& state) {
  const fg::PoseFeatures& pf = features();
  const int n = pf.frame_count(), k = 3 * pf.used_joint_count();
  std::vector<float> out(static_cast<std::size_t>(kSlabRows) * static_cast<std::size_t>(n), 1.0f);
  const float* a = pf.frames().uvt.data();
  openblas_set_num_threads(1);
  for (auto _ : state) {
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, kSlabRows, n, k, 1.0f, a, k, a, k, 0.0f,
                out.data(), n);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["pairs/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kSlabRows * n, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SgemmSlabBaseline)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
