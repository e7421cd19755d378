// Google Benchmark for the core library: BVH parsing (bytes/s of the
// largest real file, or a generated one), and forward kinematics
// (joint-frames/s), each next to a baseline measured in the same run.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/core/forward_kinematics.h"

namespace {

namespace fs = std::filesystem;

// The CMU figure-eights walk (3.3 MB) when present, else a generated clip of
// the same shape (31 joints, 4479 frames).
const std::string& bvh_text() {
  static const std::string text = [] {
    const char* env = std::getenv("FATGRAPH_MOCAP_DIR");
    const fs::path file = fs::path(env ? env : FATGRAPH_MOCAP_DIR) / "walk/cmu_cgspeed/144_03.bvh";
    if (std::ifstream in{file, std::ios::binary})
      return std::string(std::istreambuf_iterator<char>(in), {});
    fg::Motion m;
    m.skeleton.add_joint("Hips", -1, {0, 1, 0}, fg::RotationOrder::kZYX, true);
    for (int j = 1; j < 31; ++j)
      m.skeleton.add_joint("J" + std::to_string(j), (j - 1) / 2, {0.1f, 0.05f, 0});
    m.resize(4479);
    for (int f = 0; f < m.frame_count; ++f)
      for (auto& q : m.frame_rotations(f))
        q = fg::euler_to_quat({static_cast<float>(std::sin(f)) * 40, 10, -20},
                              fg::RotationOrder::kZYX);
    std::ostringstream out;
    fg::write_bvh(out, m, {.unit_scale = 17.7});
    return out.str();
  }();
  return text;
}

void BM_ParseBvh(benchmark::State& state) {
  const std::string& text = bvh_text();
  for (auto _ : state) {
    auto m = fg::parse_bvh(text, "bench.bvh");
    benchmark::DoNotOptimize(m);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseBvh)->Unit(benchmark::kMillisecond);

// Baseline: strtod over every number of the same text.
void BM_StrtodBaseline(benchmark::State& state) {
  const std::string& text = bvh_text();
  for (auto _ : state) {
    double sum = 0;
    const char* p = text.c_str();
    const char* end = p + text.size();
    while (p < end) {
      char* next = nullptr;
      const double v = std::strtod(p, &next);
      if (next == p)
        ++p;
      else {
        sum += v;
        p = next;
      }
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_StrtodBaseline)->Unit(benchmark::kMillisecond);

void BM_ForwardKinematicsAllFrames(benchmark::State& state) {
  auto m = fg::parse_bvh(bvh_text(), "bench.bvh");
  if (!m) {
    state.SkipWithError(m.error().to_string().c_str());
    return;
  }
  std::vector<fg::Vec3> out(static_cast<std::size_t>(m->frame_count * m->joint_count()));
  std::vector<fg::Transform> scratch(static_cast<std::size_t>(m->joint_count()));
  for (auto _ : state) {
    fg::global_positions(*m, out, scratch);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * out.size()));
}
BENCHMARK(BM_ForwardKinematicsAllFrames)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
