#include "distance_tile.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>

#include "distance_prefix.h"
#include "distance_refine.h"

namespace fg::detail {

namespace {

// Runs of valid window starts among [s0, s1].
void window_runs(const PoseFeatures& pf, int s0, int s1, std::vector<Run>& runs) {
  runs.clear();
  for (int c = pf.clip_of(s0); c < pf.clip_count() && pf.clip_first(c) <= s1; ++c) {
    const int first = std::max(s0, pf.clip_first(c));
    const int last = std::min(s1, pf.clip_first(c + 1) - pf.window());
    if (first <= last) runs.push_back({first, last});
  }
}

template <typename T>
void grow(std::vector<T, detail::CacheAligned<T>>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

}  // namespace

void build_row_features(const PoseFeatures& pf, int first, int last, RowFeatures& g) {
  const auto K = static_cast<std::size_t>(pf.used_joint_count());
  const auto n = static_cast<std::size_t>(last - first);
  g.first = first;
  g.data.resize(n * (4 * K + 1));
  for (std::size_t f = 0; f < n; ++f) {
    const float* src = pf.frames().uvt.data() + (static_cast<std::size_t>(first) + f) * 3 * K;
    float* d = g.data.data() + f * (4 * K + 1);
    d[4 * K] = pf.frames().h[static_cast<std::size_t>(first) + f];
    for (std::size_t k = 0; k < K; ++k) {
      const float u = src[k], v = src[K + k], t = src[2 * K + k];
      d[k] = u - v;
      d[K + k] = u;
      d[2 * K + k] = v;
      d[3 * K + k] = t;
    }
  }
}

void build_column_chunk(const PoseFeatures& pf, int g0, int g1, ColumnChunk& c) {
  c.g0 = g0;
  c.g1 = g1;
  c.sb0 = pf.window_start(c.g0);
  c.sb1 = pf.window_start(c.g1 - 1);
  const int nb = c.sb1 - c.sb0 + pf.window();
  pack_columns(pf.frames().uvt.data() + static_cast<std::size_t>(c.sb0) * 3 *
                                            static_cast<std::size_t>(pf.used_joint_count()),
               pf.frames().h.data() + c.sb0, nb, pf.used_joint_count(), c.packed);
  const auto& fr = pf.frames();
  c.centroids.assign(6 * kLd, 0.0);
  for (int b = 0; b < nb; ++b) {
    const auto g = static_cast<std::size_t>(c.sb0 + b), i = static_cast<std::size_t>(b);
    c.centroids[i] = fr.cx[g];
    c.centroids[2 * kLd + i] = fr.cz[g];
    c.centroids[3 * kLd + i] = fr.self_e[g];
    c.centroids[4 * kLd + i] = fr.mx[g];
    c.centroids[5 * kLd + i] = fr.mz[g];
  }
}

void compute_tile(const PoseFeatures& pf, const RowFeatures& rows_f, const ColumnChunk& chunk,
                  int r0, int r1, float* out, std::size_t stride, Scratch& sc) {
  const auto& fr = pf.frames();
  const int L = pf.window();
  const auto K = static_cast<std::size_t>(pf.used_joint_count());
  const int g0 = chunk.g0, g1 = chunk.g1, sb0 = chunk.sb0, sb1 = chunk.sb1;
  // Window starts that the rows need, and the frames under them.
  const int sa0 = pf.window_start(r0), sa1 = pf.window_start(r1 - 1);
  const int ma = sa1 - sa0 + L, nb = sb1 - sb0 + L;
  const float* ua = rows_f.data.data() + static_cast<std::size_t>(sa0 - rows_f.first) * (4 * K + 1);
  const detail::PackedColumns& packed = chunk.packed;
  grow(sc.planes, 3 * kPlane);

  Tile t;
  t.avx512 = packed.lanes == 16;
  t.wj = fr.weight_sum;
  const double wl = fr.weight_sum * L;
  t.scale = 1.0 / (wl * pf.height() * pf.height());
  t.window = L;

  const int nwin = sb1 - sb0 + 1;
  // Direct: the chunk lies in one clip, so output column i shows window
  // column clamp(i − shift, 0, nwin − 1) (the clip's first and last frames
  // repeat its end windows). A window row is then written straight into
  // the first output row that shows it, at column offset `shift`, and the
  // repeated edge columns are filled after; chunks of several short clips
  // go through the staging rows dw and are copied by segments.
  const bool direct = pf.clip_of(g0) == pf.clip_of(g1 - 1);
  int shift = 0;
  if (direct)
    while (shift + 1 < g1 - g0 && pf.window_start(g0 + shift + 1) == sb0) ++shift;
  // Window rows to output rows: row_frames[a] is the first frame in [r0, r1)
  // whose window starts at sa0 + a (frames of one window are consecutive).
  const int mrows = sa1 - sa0 + 1;
  sc.row_frames.assign(static_cast<std::size_t>(mrows) + 1, r1);
  for (int f = r1 - 1; f >= r0; --f)
    sc.row_frames[static_cast<std::size_t>(pf.window_start(f) - sa0)] = f;
  const auto ldw = static_cast<std::size_t>(nwin);
  if (!direct) {
    grow(sc.dw, static_cast<std::size_t>(mrows) * ldw);
    // Output columns to window columns in runs of consecutive windows (the
    // clip ends repeat their nearest full window), for the final copy.
    sc.segments.clear();
    const int n = g1 - g0;
    for (int g = 0; g < n;) {
      const int src = pf.window_start(g0 + g) - sb0;
      int e = g + 1;
      while (e < n && pf.window_start(g0 + e) - sb0 == src + (e - g)) ++e;
      sc.segments.push_back({g, src, e - g});
      g = e;
    }
  }

  // The ring holds a whole strip plus the W + 1 rows before it, so that the
  // strip can be swept panel by panel: a panel's first column needs row
  // f − 1 of the panel before, and its windows row a − 1.
  const auto ring = static_cast<std::size_t>(kStrip + L + 1);
  grow(sc.prefix, (ring + 1) * kPrefixRow);
  std::fill(sc.prefix.begin() + static_cast<std::ptrdiff_t>(ring * kPrefixRow),
            sc.prefix.begin() + static_cast<std::ptrdiff_t>((ring + 1) * kPrefixRow), 0.0);
  window_runs(pf, sa0, sa1, sc.row_runs);
  window_runs(pf, sb0, sb1, sc.col_runs);
  sc.row_valid.assign(static_cast<std::size_t>(mrows), 0);
  for (const Run& rr : sc.row_runs)
    std::fill(sc.row_valid.begin() + (rr.first - sa0), sc.row_valid.begin() + (rr.last - sa0 + 1),
              1);
  auto slot = [&](int f) {
    return sc.prefix.data() + (f < 0 ? ring : static_cast<std::size_t>(f) % ring) * kPrefixRow;
  };
  for (int f0 = 0; f0 < ma; f0 += kStrip) {
    const int rows = std::min(kStrip, ma - f0);
    detail::pair_products(ua + static_cast<std::size_t>(f0) * (4 * K + 1), rows, packed,
                          sc.planes.data(), sc.planes.data() + kPlane,
                          sc.planes.data() + 2 * kPlane, kLd);
    // Per row, which panels hold a pair under kRefineBelow (bit p: window
    // columns [p kPanel, (p + 1) kPanel)), so that only those are rescanned.
    std::uint32_t below[kStrip] = {};
    int panel = 0;
    // Panels start on window columns that are multiples of kPanel, so that
    // the streams indexed by window column are cache-line aligned.
    for (int c0 = 0; c0 < nb;) {
      const int c1 = std::min(nb, (c0 < L - 1 ? L - 1 : c0) + kPanel);
      for (int f = f0; f < f0 + rows; ++f) {
        const int a = f - L + 1;
        const bool finish = a >= 0 && sc.row_valid[static_cast<std::size_t>(a)] != 0;
        const std::size_t fg = static_cast<std::size_t>(sa0 + f);
        float* out_row = nullptr;
        double mxa = 0.0, mza = 0.0, selfa = 0.0;
        if (finish) {
          const int first_frame = sc.row_frames[static_cast<std::size_t>(a)];
          out_row = direct ? out + static_cast<std::size_t>(first_frame - r0) * stride + shift
                           : sc.dw.data() + static_cast<std::size_t>(a) * ldw;
          const auto sa = static_cast<std::size_t>(sa0 + a);
          mxa = fr.mx[sa] * wl;
          mza = fr.mz[sa] * wl;
          selfa = fr.self_e[sa];
        }
        if (prefix_row(t, c0, c1, sc.planes.data() + static_cast<std::size_t>(f - f0) * kLd,
                       chunk.centroids.data(), slot(f - 1), slot(f), slot(a - 1), fr.cx[fg] * t.wj,
                       fr.cz[fg] * t.wj, mxa, mza, selfa, out_row))
          below[f - f0] |= std::uint32_t{1} << panel;
      }
      c0 = c1;
      ++panel;
    }
    // The strip's finished window rows: recompute near-zero pairs, zero the
    // window against itself, repeat rows that several frames share.
    for (int f = f0; f < f0 + rows; ++f) {
      const int a = f - L + 1;
      if (a < 0 || sc.row_valid[static_cast<std::size_t>(a)] == 0) continue;
      const int first_frame = sc.row_frames[static_cast<std::size_t>(a)];
      float* row = out + static_cast<std::size_t>(first_frame - r0) * stride;
      float* out_row = direct ? row + shift : sc.dw.data() + static_cast<std::size_t>(a) * ldw;
      const int s = sa0 + a;
      for (const Run& cr : sc.col_runs) {
        float* o = out_row + (cr.first - sb0);
        const int n = cr.last - cr.first + 1;
        const int self = s >= cr.first && s <= cr.last ? s - cr.first : -1;
        for (std::uint32_t bits = below[f - f0]; bits != 0; bits &= bits - 1) {
          // The flagged panel's window columns, within this run.
          const int p0 = std::countr_zero(bits) * kPanel - (cr.first - sb0);
          const int lo = std::max(0, p0), hi = std::min(n, p0 + kPanel);
          if (lo < hi) refine_row(pf, s, cr.first + lo, o + lo, hi - lo, self - lo);
        }
        // A window against itself is exactly 0.
        if (self >= 0) o[self] = 0.0f;
      }
      if (direct) {
        // The clip's first and last columns repeat its end windows.
        std::fill(row, row + shift, row[shift]);
        std::fill(row + shift + nwin, row + (g1 - g0), row[shift + nwin - 1]);
        // Frames at a clip's start share its first window: repeat the row.
        for (int g = first_frame + 1; g < r1 && pf.window_start(g) == s; ++g)
          std::memcpy(out + static_cast<std::size_t>(g - r0) * stride, row,
                      static_cast<std::size_t>(g1 - g0) * sizeof(float));
      }
    }
  }
  if (direct) return;
  for (int f = r0; f < r1; ++f) {
    const float* src = sc.dw.data() + static_cast<std::size_t>(pf.window_start(f) - sa0) * ldw;
    float* dst = out + static_cast<std::size_t>(f - r0) * stride;
    for (const Segment& sg : sc.segments)
      std::memcpy(dst + sg.dst, src + sg.src, static_cast<std::size_t>(sg.count) * sizeof(float));
  }
}

}  // namespace fg::detail
