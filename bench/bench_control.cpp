// Google Benchmark for the 2D control lookup (runtime/parameter_space.h):
// Character::set_control and the bare control_weights() bilinear lookup on
// the parameter space of a compiled synthetic walk (80 steps, 4 clips), next
// to a baseline in the same run: copying the edge's weight vector, the least
// any weight change costs. Report the ratio, not the nanoseconds (machines
// differ).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/graph_builder.h"
#include "fatgraph/offline/synthetic_walk.h"
#include "fatgraph/runtime/character.h"

namespace {

const fg::rt::Asset& walk_asset() {
  static const fg::rt::Asset asset = [] {
    std::vector<fg::Motion> clips;
    fg::Project project;
    for (int seed = 11; seed < 15; ++seed) {
      fg::SyntheticWalkOptions o;
      o.steps = 20;
      o.seed = static_cast<std::uint64_t>(seed);
      clips.push_back(fg::generate_synthetic_walk(o)->motion);
      fg::ProjectClip pc;
      pc.path = "walk_" + std::to_string(seed) + ".bvh";
      pc.frames = clips.back().frame_count;
      project.clips.push_back(pc);
    }
    std::vector<const fg::Motion*> pointers;
    for (const fg::Motion& m : clips) pointers.push_back(&m);
    auto features = fg::PoseFeatures::build(pointers);
    project.fps = clips[0].fps();
    project.graph = *fg::build_fat_graph(*features, {});
    return *fg::compile_project(project, clips, *features);
  }();
  return asset;
}

void BM_CopyWeightsBaseline(benchmark::State& state) {
  const fg::rt::Asset& a = walk_asset();
  std::vector<float> from(static_cast<std::size_t>(a.fat_edges()[0].member_count), 0.25f);
  std::vector<float> to(from.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(from.data());
    std::copy(from.begin(), from.end(), to.begin());
    benchmark::ClobberMemory();
  }
  state.counters["members"] = static_cast<double>(from.size());
}
BENCHMARK(BM_CopyWeightsBaseline);

void BM_ControlWeights(benchmark::State& state) {
  const fg::rt::Asset& a = walk_asset();
  const fg::rt::ParameterSpace* space = fg::rt::find_parameter_space(a, 0);
  std::vector<float> w(static_cast<std::size_t>(a.fat_edges()[0].member_count));
  float u = -1.0f;
  for (auto _ : state) {
    fg::rt::control_weights(a, *space, u, 0.37f * u, w);
    benchmark::DoNotOptimize(w.data());
    u = u > 1.0f ? -1.0f : u + 0.013f;
  }
}
BENCHMARK(BM_ControlWeights);

void BM_SetControl(benchmark::State& state) {
  const fg::rt::Asset& a = walk_asset();
  auto ch = fg::rt::Character::create(a);
  float u = -1.0f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ch->set_control(u, 0.37f * u));
    u = u > 1.0f ? -1.0f : u + 0.013f;
  }
}
BENCHMARK(BM_SetControl);

}  // namespace

BENCHMARK_MAIN();
