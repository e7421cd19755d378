#include "runtime_cost.h"

#include <chrono>
#include <iostream>
#include <optional>
#include <system_error>
#include <vector>

#include "fatgraph/core/frame_count.h"
#include "fatgraph/runtime/crowd.h"

namespace fg::cli {

namespace {

// Sets every fat edge's weights of every character: `k` non-zero (0 = all).
void set_weights(std::span<rt::Character> chars, const rt::Asset& asset, int k,
                 std::uint64_t seed) {
  std::uint64_t rng = seed;
  for (rt::Character& c : chars)
    for (int e = 0; e < static_cast<int>(asset.fat_edges().size()); ++e) {
      const int n = asset.fat_edges()[static_cast<std::size_t>(e)].member_count;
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

}  // namespace

Result<CrowdRun> run_crowd(const rt::Asset& asset, int characters, int threads, double seconds,
                           int k, const rt::CharacterOptions& options) {
  std::vector<rt::Character> chars;
  chars.reserve(static_cast<std::size_t>(characters));
  for (int i = 0; i < characters; ++i) {
    rt::CharacterOptions o = options;
    o.start_heading = static_cast<float>(i) * 0.7f;
    o.start_position = {static_cast<float>(i % 100), 0.0f, static_cast<float>(i / 100)};
    auto c = rt::Character::create(asset, o);
    if (!c) return c.error();
    chars.push_back(std::move(*c));
  }
  set_weights(chars, asset, k, 12345);
  std::optional<rt::Crowd> started;
  try {
    started.emplace(std::move(chars), threads);
  } catch (const std::system_error& e) {
    // Threads are a resource like memory: a ulimit or a busy machine may
    // refuse them. The crowd has joined those it started.
    return Error{"", 0,
                 "cannot start " + std::to_string(threads) + " threads (" + e.what() +
                     "); ask for fewer with --threads"};
  }
  rt::Crowd& crowd = *started;
  const float dt = static_cast<float>(1.0 / asset.fps());
  // Desynchronise: each character a different distance into its edge.
  for (int i = 0; i < 7; ++i) crowd.update(dt * static_cast<float>(i + 1));
  const int frames = std::max(1, static_cast<int>(frame_count_for(seconds, asset.fps())) - 1);
  double weights = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) crowd.update(dt, true);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const rt::Character& c : crowd.characters()) weights += c.active_members();
  return CrowdRun{elapsed, static_cast<long>(frames) * characters, weights / characters};
}

double run_copy_fk_baseline(const rt::Asset& asset, int characters, double seconds) {
  const int joints = asset.joint_count();
  std::vector<Quat> rot(static_cast<std::size_t>(joints));
  std::vector<Transform> out(static_cast<std::size_t>(joints));
  const int frames = std::max(1, static_cast<int>(frame_count_for(seconds, asset.fps())) - 1);
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f)
    for (int c = 0; c < characters; ++c) {
      const int frame = (f + c * 7) % asset.frame_count();
      for (int j = 0; j < joints; ++j) rot[static_cast<std::size_t>(j)] = asset.rotation(frame, j);
      out[0] = {rot[0], Vec3{}};
      for (int j = 1; j < joints; ++j) {
        const Transform& p =
            out[static_cast<std::size_t>(asset.skeleton().parents[static_cast<std::size_t>(j)])];
        out[static_cast<std::size_t>(j)] = {
            p.rotation * rot[static_cast<std::size_t>(j)],
            transform_point(p, asset.skeleton().offsets[static_cast<std::size_t>(j)])};
      }
      sink += out[static_cast<std::size_t>(joints - 1)].translation.x;
    }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sink == 12345.678) std::cout << "";  // keeps the loop from being optimised away
  return elapsed;
}

}  // namespace fg::cli
