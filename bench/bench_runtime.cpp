// Google Benchmark for the run time's joint blend: the power iteration of
// blend.h (1 and 2 steps) against normalised lerp with sign fixing, per joint
// and member count, on quaternions spread like one joint across a fat edge.
// `fatgraph bench runtime` measures the whole character update.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "fatgraph/runtime/blend.h"

namespace {

using fg::Quat;
struct Samples {
  std::vector<Quat> q;
  std::vector<float> w;
  Quat start;
};

// 256 joints' worth of `members` samples each, ~0.2 rad apart.
std::vector<Samples> make(int members) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<Samples> out(256);
  for (Samples& s : out) {
    const Quat centre = fg::normalize(Quat{n(rng), n(rng), n(rng), n(rng)});
    for (int i = 0; i < members; ++i) {
      s.q.push_back(fg::quat_from_rotation_vector(fg::Vec3{n(rng), n(rng), n(rng)} * 0.1f) *
                    centre);
      s.w.push_back(1.0f / static_cast<float>(members));
    }
    s.start = fg::quat_from_rotation_vector(fg::Vec3{0.01f, 0.0f, 0.0f}) * centre;
  }
  return out;
}

// One blend per iteration over 256 joints' samples; `steps` 0 = nlerp.
template <int steps>
void BM_Blend(benchmark::State& state) {
  const auto data = make(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) {
    const Samples& s = data[i++ & 255];
    if constexpr (steps == 0)
      benchmark::DoNotOptimize(fg::rt::blend_rotations_nlerp(s.q, s.w));
    else
      benchmark::DoNotOptimize(fg::rt::blend_rotations_power(s.q, s.w, s.start, steps));
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_BlendNlerp(benchmark::State& state) { BM_Blend<0>(state); }
void BM_BlendPower1(benchmark::State& state) { BM_Blend<1>(state); }
void BM_BlendPower2(benchmark::State& state) { BM_Blend<2>(state); }
BENCHMARK(BM_BlendNlerp)->Arg(2)->Arg(4)->Arg(8)->Arg(28);
BENCHMARK(BM_BlendPower1)->Arg(2)->Arg(4)->Arg(8)->Arg(28);
BENCHMARK(BM_BlendPower2)->Arg(2)->Arg(4)->Arg(8)->Arg(28);

}  // namespace

BENCHMARK_MAIN();
