#include "fatgraph/offline/distance_matrix.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <string>
#include <utility>

#include "block_buffer.h"
#include "distance_tile.h"

namespace fg {

using detail::BlockBuffer;
using detail::ColumnChunk;
using detail::kChunk;
using detail::RowFeatures;
using detail::Scratch;

Status for_each_distance_block(const PoseFeatures& pf, const DistanceRegion& region,
                               const std::function<void(const DistanceBlock&)>& block,
                               const DistanceRunOptions& options) {
  const int n = pf.frame_count();
  if (region.row_first < 0 || region.row_first > region.row_end || region.row_end > n ||
      region.col_first < 0 || region.col_first > region.col_end || region.col_end > n)
    return Error{"distance matrix", 0,
                 "region outside the corpus's " + std::to_string(n) + " frames"};
  if (options.block_rows < 1) return Error{"distance matrix", 0, "block_rows must be >= 1"};
  const int rows = region.row_end - region.row_first, cols = region.col_end - region.col_first;
  if (rows == 0 || cols == 0) return Ok{};

  // Column chunks of at most kChunk columns that follow the clips: a clip
  // longer than kChunk gets chunks of its own (split evenly), shorter
  // clips are packed together. Tiles inside one clip then write straight
  // into the block; only packed short clips need the staging row.
  std::vector<std::pair<int, int>> spans;
  {
    int open = -1, end = region.col_first;  // the chunk of short clips being packed
    for (int c = pf.clip_of(region.col_first);
         c < pf.clip_count() && pf.clip_first(c) < region.col_end; ++c) {
      const int a = std::max(region.col_first, pf.clip_first(c));
      const int e = std::min(region.col_end, pf.clip_first(c + 1));
      if (open >= 0 && (e - a > kChunk || e - open > kChunk)) {
        spans.emplace_back(open, a);
        open = -1;
      }
      if (e - a > kChunk) {
        const int pieces = (e - a + kChunk - 1) / kChunk;
        for (int q = 0; q < pieces; ++q)
          spans.emplace_back(a + (e - a) * q / pieces, a + (e - a) * (q + 1) / pieces);
      } else if (open < 0) {
        open = a;
      }
      end = e;
    }
    if (open >= 0) spans.emplace_back(open, end);
  }
  const int chunks = static_cast<int>(spans.size());
  const int block_rows = std::min(options.block_rows, rows);
  const int blocks = (rows + block_rows - 1) / block_rows;
  // One thread needs no pool (and must not start the shared one: the graph
  // build's DTWs run here by the thousand, one thread each).
  WorkerPool* pool = nullptr;
  int threads = 1;
  if (options.threads != 1) {
    pool = options.pool != nullptr ? options.pool : &WorkerPool::shared();
    threads = options.threads > 0 ? std::min(options.threads, pool->size()) : pool->size();
  }
  threads = std::min(threads, blocks * chunks);
  const std::size_t block_size =
      static_cast<std::size_t>(block_rows) * static_cast<std::size_t>(cols);
  BlockBuffer buffer(2 * block_size);

  // Kernel inputs, built once: row features for every row window, and each
  // column chunk's windows packed (the same for every row block).
  RowFeatures rows_f;
  build_row_features(pf, pf.window_start(region.row_first),
                     pf.window_start(region.row_end - 1) + pf.window(), rows_f);
  std::vector<ColumnChunk> column_chunks(static_cast<std::size_t>(chunks));
  for (int k = 0; k < chunks; ++k) {
    detail::build_column_chunk(pf, spans[static_cast<std::size_t>(k)].first,
                               spans[static_cast<std::size_t>(k)].second,
                               column_chunks[static_cast<std::size_t>(k)]);
  }

  // Tiles are numbered block by block and taken in order by every thread.
  // Two block buffers: while the calling thread hands out block b, the
  // others already fill block b + 1; no tile of block b + 2 starts before
  // block b is handed out (its buffer is then free again).
  const int total = blocks * chunks;
  std::atomic<int> next_tile{0};
  std::atomic<int> released{0};       // blocks handed out so far
  std::atomic<int> done[2] = {0, 0};  // tiles finished in each buffer
  auto run_tile = [&](int tile, Scratch& sc) {
    const int b = tile / chunks, k = tile % chunks;
    const int r0 = region.row_first + b * block_rows;
    const int r1 = std::min(region.row_end, r0 + block_rows);
    compute_tile(pf, rows_f, column_chunks[static_cast<std::size_t>(k)], r0, r1,
                 buffer.data() + static_cast<std::size_t>(b % 2) * block_size +
                     static_cast<std::size_t>(column_chunks[static_cast<std::size_t>(k)].g0 -
                                              region.col_first),
                 static_cast<std::size_t>(cols), sc);
    done[b % 2].fetch_add(1, std::memory_order_acq_rel);
    done[b % 2].notify_all();
  };
  // Task 0, on the calling thread, hands the blocks out in order and helps
  // meanwhile; the other tasks only compute tiles.
  auto compute_tiles = [&] {
    Scratch sc;
    for (int tile = next_tile.fetch_add(1); tile < total; tile = next_tile.fetch_add(1)) {
      const int b = tile / chunks;
      for (int r = released.load(std::memory_order_acquire); b >= r + 2;
           r = released.load(std::memory_order_acquire))
        released.wait(r);
      run_tile(tile, sc);
    }
  };
  auto hand_out_blocks = [&] {
    Scratch sc;
    for (int b = 0; b < blocks; ++b) {
      std::atomic<int>& finished = done[b % 2];
      for (;;) {
        const int d = finished.load(std::memory_order_acquire);
        if (d == chunks) break;
        // Help with blocks b and b + 1 (whose buffer is free); otherwise wait.
        int tile = next_tile.load();
        if (tile < total && tile / chunks <= b + 1) {
          if (next_tile.compare_exchange_weak(tile, tile + 1)) run_tile(tile, sc);
          continue;
        }
        finished.wait(d);
      }
      const int r0 = region.row_first + b * block_rows;
      const int r1 = std::min(region.row_end, r0 + block_rows);
      block(DistanceBlock{r0, r1 - r0, region.col_first, cols,
                          buffer.data() + static_cast<std::size_t>(b % 2) * block_size,
                          static_cast<std::size_t>(cols)});
      if (options.progress) options.progress(static_cast<double>(b + 1) / blocks);
      finished.store(0, std::memory_order_relaxed);
      released.store(b + 1, std::memory_order_release);
      released.notify_all();
    }
  };
  // WorkerPool::run runs task 0 on this thread, and tile tasks wait for it
  // only, as its contract allows.
  if (pool == nullptr || threads == 1)
    hand_out_blocks();
  else
    pool->run(threads, [&](int task, int) {
      if (task == 0)
        hand_out_blocks();
      else
        compute_tiles();
    });
  return Ok{};
}

Status for_each_distance_block(const PoseFeatures& pf,
                               const std::function<void(const DistanceBlock&)>& block,
                               const DistanceRunOptions& options) {
  return for_each_distance_block(pf, DistanceRegion{0, pf.frame_count(), 0, pf.frame_count()},
                                 block, options);
}

Result<std::vector<float>> distance_matrix(const PoseFeatures& pf,
                                           const DistanceRunOptions& options) {
  const int n = pf.frame_count();
  if (n > kMaxFullMatrixFrames)
    return Error{"distance matrix", 0,
                 std::to_string(n) + " frames is too many for the full matrix (at most " +
                     std::to_string(kMaxFullMatrixFrames) + "); stream it in row blocks"};
  std::vector<float> d(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  auto status = for_each_distance_block(
      pf,
      [&](const DistanceBlock& b) {
        for (int r = 0; r < b.row_count; ++r)
          std::memcpy(
              d.data() + static_cast<std::size_t>(b.first_row + r) * static_cast<std::size_t>(n),
              b.values + static_cast<std::size_t>(r) * b.stride,
              static_cast<std::size_t>(n) * sizeof(float));
      },
      options);
  if (!status) return status.error();
  return d;
}

}  // namespace fg
