#include "fatgraph/offline/graph_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>
#include <utility>

#include "fatgraph/offline/distance_matrix.h"
#include "fatgraph/offline/dtw.h"
#include "fatgraph/offline/graph_parts.h"

namespace fg {

int fat_edge_of(const FatGraph& graph, int edge) {
  for (std::size_t f = 0; f < graph.fat_edges.size(); ++f)
    for (int m : graph.fat_edges[f].members)
      if (m == edge) return static_cast<int>(f);
  return -1;
}

namespace {

struct Candidate {
  int frame;
  float value;
};

// Whether any of p[0..16) is <= `thr`, the float nearest the double
// threshold: every float d with d < threshold (in double) has d <= thr, since
// no float lies strictly between the threshold and its nearest float.
bool any_below(const float* p, float thr) {
  int hit = 0;
  for (int k = 0; k < 16; ++k) hit |= p[k] <= thr ? 1 : 0;
  return hit != 0;
}

// Whether frames a and b have the same feet on the floor (true without labels).
bool same_contacts(const PoseFeatures& f, int a, int b) {
  for (int l = 0; l < f.contact_legs(); ++l)
    if (f.planted(a, l) != f.planted(b, l)) return false;
  return true;
}

// Local minima of one row inside each clip, below the threshold (with
// `match_contacts`, only those whose feet are on the floor as the base's),
// then a greedy pass from the smallest value that keeps minima at least
// `gap` apart. A plateau counts once, at its first frame.
void row_match_set(const PoseFeatures& f, const float* row, int base, double threshold, int gap,
                   bool match_contacts, std::vector<Candidate>& scratch, std::vector<int>& out) {
  scratch.clear();
  const auto thr = static_cast<float>(threshold);
  for (int c = 0; c < f.clip_count(); ++c) {
    const int first = f.clip_first(c), end = f.clip_first(c + 1);
    for (int t = first; t < end; ++t) {
      // Most of a row is far above the threshold: skip it 16 at a time with
      // a branch-free test that never skips a candidate (any_below).
      if ((t - first) % 16 == 0 && t + 16 <= end && !any_below(row + t, thr)) {
        t += 15;
        continue;
      }
      const float d = row[t];
      if (!(d < threshold)) continue;
      if (t > first && !(d < row[t - 1])) continue;
      if (t + 1 < end && !(d <= row[t + 1])) continue;
      if (match_contacts && !same_contacts(f, t, base)) continue;
      scratch.push_back({t, d});
    }
  }
  // The base itself always matches (D = 0), even inside a plateau.
  scratch.push_back({base, -1.0f});
  std::sort(scratch.begin(), scratch.end(), [](const Candidate& a, const Candidate& b) {
    return a.value < b.value || (a.value == b.value && a.frame < b.frame);
  });
  out.clear();
  std::set<int> kept;
  for (const Candidate& c : scratch) {
    const int clip = f.clip_of(c.frame);
    auto it = kept.lower_bound(c.frame);
    bool clear = true;
    if (it != kept.end() && *it - c.frame < gap && f.clip_of(*it) == clip) clear = false;
    if (clear && it != kept.begin()) {
      const int prev = *std::prev(it);
      if (c.frame - prev < gap && f.clip_of(prev) == clip) clear = false;
    }
    if (clear) kept.insert(c.frame);
  }
  out.assign(kept.begin(), kept.end());
}

struct RowScan {
  std::vector<std::vector<int>> matches;  // per base frame
  std::vector<double> mean_distance;      // over each base's matches
};

Status scan_rows(const PoseFeatures& f, double threshold, int gap, bool match_contacts,
                 const std::function<void(double)>& progress, const StageProgress& stage,
                 WorkerPool* pool, RowScan& scan) {
  const int n = f.frame_count();
  scan.matches.assign(static_cast<std::size_t>(n), {});
  scan.mean_distance.assign(static_cast<std::size_t>(n), 0.0);
  std::vector<Candidate> scratch;
  DistanceRunOptions run;
  run.pool = pool;
  if (progress || stage)
    run.progress = [&](double x) {
      if (progress) progress(0.7 * x);
      if (stage) stage(kStageMatchSearch, x);
    };
  return for_each_distance_block(
      f,
      [&](const DistanceBlock& block) {
        for (int r = 0; r < block.row_count; ++r) {
          const int base = block.first_row + r;
          const float* row = block.values + static_cast<std::size_t>(r) * block.stride;
          auto& m = scan.matches[static_cast<std::size_t>(base)];
          row_match_set(f, row, base, threshold, gap, match_contacts, scratch, m);
          double sum = 0.0;
          for (int t : m) sum += row[t];
          scan.mean_distance[static_cast<std::size_t>(base)] =
              m.empty() ? 0.0 : sum / static_cast<double>(m.size());
        }
      },
      run);
}

// Frames within `gap` of a match of an existing hub (same clip) are taken:
// a new hub may not sit there, and does not count them as its matches.
class TakenFrames {
 public:
  TakenFrames(const PoseFeatures& f, int gap)
      : f_(f), gap_(gap), taken_(static_cast<std::size_t>(f.frame_count()), 0) {}
  void take(int m) {
    const int clip = f_.clip_of(m);
    const int lo = std::max(f_.clip_first(clip), m - gap_ + 1);
    const int hi = std::min(f_.clip_first(clip + 1), m + gap_);
    for (int t = lo; t < hi; ++t) taken_[static_cast<std::size_t>(t)] = 1;
  }
  bool operator()(int t) const { return taken_[static_cast<std::size_t>(t)] != 0; }
  bool free(int t) const { return !(*this)(t); }
  void clear() { std::fill(taken_.begin(), taken_.end(), 0); }

 private:
  const PoseFeatures& f_;
  int gap_;
  std::vector<char> taken_;
};

std::vector<int> apply_hand_edits(std::vector<int> matches, const Hub& previous) {
  for (int a : previous.added) matches.push_back(a);
  std::sort(matches.begin(), matches.end());
  matches.erase(std::unique(matches.begin(), matches.end()), matches.end());
  std::erase_if(matches, [&](int t) {
    return std::find(previous.removed.begin(), previous.removed.end(), t) != previous.removed.end();
  });
  return matches;
}

int find_edge(const FatGraph& g, int clip, int first, int end) {
  for (std::size_t e = 0; e < g.edges.size(); ++e)
    if (g.edges[e].clip == clip && g.edges[e].first == first && g.edges[e].end == end)
      return static_cast<int>(e);
  return -1;
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

// The global frame that shows `frame`'s pose mirrored (GraphBuildOptions::
// mirror_clip), or -1.
int mirror_frame(const PoseFeatures& f, const std::vector<int>& mirror_clip, int frame) {
  if (mirror_clip.empty()) return -1;
  const int clip = f.clip_of(frame);
  const int partner = mirror_clip[static_cast<std::size_t>(clip)];
  if (partner < 0) return -1;
  return f.clip_first(partner) + (frame - f.clip_first(clip));
}

// With mirrored clips, the share of a hub's matches whose mirror frames lie
// within the gap of its own matches above which the hub counts as its own
// mirror image (no mirrored partner). Measured (docs/graph.md, "Mirrored
// hubs"): 0-15% on the walks, 63-93% on the tennis, sneaking and kicks.
constexpr double kMirrorHubSelfShare = 0.5;

// The share of the motion above which the largest strongly connected part is
// the loop the automatic hub search protects (see build_fat_graph).
constexpr double kMainPartShare = 0.5;

// Whether segments lasting `shortest` and `longest` frame steps (from one
// hub frame to the next) may share a fat edge: kMaxFatEdgeLengthRatio.
bool within_length_ratio(int shortest, int longest) {
  return longest <= kMaxFatEdgeLengthRatio * shortest;
}

// Whether two edges' segments are linked (segment distance under the edge
// threshold), remembered per pair of segments: the automatic hub search asks
// the same pairs again after every hub, and the final grouping asks them
// once more. Each DTW stops as soon as the distance is proven at or above
// the threshold (DtwOptions::abandon_at), which decides every pair exactly as
// the full programme does.
class SegmentLinks {
 public:
  SegmentLinks(const PoseFeatures& f, double edge_threshold)
      : f_(f), limit_sq_(edge_threshold * edge_threshold) {
    options_.want_path = false;
    options_.run.threads = 1;
    // Smaller row blocks than the default so that abandoning saves most of
    // the distances too, not only the programme.
    options_.run.block_rows = 32;
    options_.abandon_at = limit_sq_;
  }

  // The segment distance of two edges when they are linked (under the edge
  // threshold, lengths within kMaxFatEdgeLengthRatio), else +infinity.
  Result<double> distance(const Edge& a, const Edge& b) {
    // Durations in frames: the last frame is the next edge's first.
    const int la = a.end - a.first - 1, lb = b.end - b.first - 1;
    if (!within_length_ratio(std::min(la, lb), std::max(la, lb)))
      return std::numeric_limits<double>::infinity();
    const bool a_first = a.first < b.first || (a.first == b.first && a.end <= b.end);
    const Edge& x = a_first ? a : b;
    const Edge& y = a_first ? b : a;
    const Key key{pack(x.first, x.end), pack(y.first, y.end)};
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
    auto d = dtw(f_, x.first, x.end, y.first, y.end, options_);
    if (!d) return d.error();
    ++dtw_runs_;
    if (d->abandoned) ++dtw_abandoned_;
    const double value =
        d->distance < limit_sq_ ? d->distance : std::numeric_limits<double>::infinity();
    cache_.emplace(key, value);
    return value;
  }
  Result<bool> linked(const Edge& a, const Edge& b) {
    auto d = distance(a, b);
    if (!d) return d.error();
    return std::isfinite(*d);
  }
  std::size_t dtw_runs() const { return dtw_runs_; }
  std::size_t dtw_abandoned() const { return dtw_abandoned_; }

 private:
  using Key = std::pair<std::uint64_t, std::uint64_t>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return std::hash<std::uint64_t>{}(k.first * 0x9E3779B97F4A7C15ull ^ k.second);
    }
  };
  static std::uint64_t pack(int first, int end) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(first)) << 32) |
           static_cast<std::uint32_t>(end);
  }
  const PoseFeatures& f_;
  double limit_sq_;
  DtwOptions options_;
  std::unordered_map<Key, double, KeyHash> cache_;
  std::size_t dtw_runs_ = 0, dtw_abandoned_ = 0;
};

// Edges between consecutive hub frames of each clip; a frame claimed by two
// hubs goes to the first.
std::vector<Edge> edges_between_hubs(const PoseFeatures& f, const std::vector<Hub>& hubs) {
  std::map<int, int> hub_at;
  for (std::size_t h = 0; h < hubs.size(); ++h)
    for (int m : hubs[h].matches) hub_at.emplace(m, static_cast<int>(h));
  std::vector<Edge> edges;
  for (auto it = hub_at.begin(); it != hub_at.end(); ++it) {
    auto next = std::next(it);
    if (next == hub_at.end()) break;
    const int clip = f.clip_of(it->first);
    if (f.clip_of(next->first) != clip) continue;
    edges.push_back({clip, it->first, next->first + 1, it->second, next->second});
  }
  return edges;
}

// Edge indices grouped by their ordered pair of hubs.
std::map<std::pair<int, int>, std::vector<int>> edges_by_hubs(const std::vector<Edge>& edges) {
  std::map<std::pair<int, int>, std::vector<int>> by_hubs;
  for (std::size_t e = 0; e < edges.size(); ++e)
    by_hubs[{edges[e].from, edges[e].to}].push_back(static_cast<int>(e));
  return by_hubs;
}

// Frames inside a blendable fat edge (one of two or more segments) of the
// graph that `hubs` give, without forming the groups: under single linkage
// an edge is in such a fat edge exactly when it is linked to at least one
// other, so each edge stops at its first link.
Result<std::vector<char>> frames_in_blendable_fat_edges(const PoseFeatures& f,
                                                        const std::vector<Hub>& hubs,
                                                        SegmentLinks& links) {
  const std::vector<Edge> edges = edges_between_hubs(f, hubs);
  std::vector<char> linked(edges.size(), 0);
  for (const auto& [key, members] : edges_by_hubs(edges)) {
    for (std::size_t a = 0; a < members.size(); ++a) {
      if (linked[static_cast<std::size_t>(members[a])]) continue;
      for (std::size_t b = 0; b < members.size(); ++b) {
        if (b == a) continue;
        auto l = links.linked(edges[static_cast<std::size_t>(members[a])],
                              edges[static_cast<std::size_t>(members[b])]);
        if (!l) return l.error();
        if (*l) {
          linked[static_cast<std::size_t>(members[a])] = 1;
          linked[static_cast<std::size_t>(members[b])] = 1;
          break;
        }
      }
    }
  }
  std::vector<char> covered(static_cast<std::size_t>(f.frame_count()), 0);
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (linked[e]) std::fill(covered.begin() + edges[e].first, covered.begin() + edges[e].end, 1);
  return covered;
}

Status group_edges(const PoseFeatures& f, FatGraph& g, double edge_threshold,
                   const std::function<void(double)>& progress, const StageProgress& stage,
                   SegmentLinks& links);

}  // namespace

Result<std::vector<int>> find_match_set(const PoseFeatures& f, int base, double threshold, int gap,
                                        bool match_contacts) {
  if (base < 0 || base >= f.frame_count())
    return Error{"", 0,
                 "base frame " + std::to_string(base) + " is outside the corpus (0.." +
                     std::to_string(f.frame_count() - 1) + ")",
                 ErrorCode::kInvalidArgument};
  if (!positive_finite(threshold))
    return Error{"", 0, "the pose threshold must be positive", ErrorCode::kInvalidArgument,
                 "pose_threshold"};
  std::vector<float> row(static_cast<std::size_t>(f.frame_count()));
  DistanceRegion region{base, base + 1, 0, f.frame_count()};
  auto status = for_each_distance_block(f, region, [&](const DistanceBlock& b) {
    std::copy(b.values, b.values + b.col_count, row.begin());
  });
  if (!status) return status.error();
  std::vector<Candidate> scratch;
  std::vector<int> out;
  row_match_set(f, row.data(), base, threshold, std::max(1, gap), match_contacts, scratch, out);
  return out;
}

Status rebuild_edges(const PoseFeatures& f, FatGraph& g, double edge_threshold,
                     const std::function<void(double)>& progress) {
  if (!positive_finite(edge_threshold))
    return Error{"", 0, "the edge threshold must be positive", ErrorCode::kInvalidArgument,
                 "edge_threshold"};
  SegmentLinks links(f, edge_threshold);
  return group_edges(f, g, edge_threshold, progress, {}, links);
}

namespace {

Status group_edges(const PoseFeatures& f, FatGraph& g, double edge_threshold,
                   const std::function<void(double)>& progress, const StageProgress& stage,
                   SegmentLinks& links) {
  g.edge_threshold = edge_threshold;
  const std::vector<Edge> previous_edges = std::move(g.edges);
  const std::vector<FatEdge> previous_fat_edges = std::move(g.fat_edges);
  g.edges = edges_between_hubs(f, g.hubs);
  if (stage) stage(kStageGrouping, 0.0);

  // Single linkage among edges that join the same ordered pair of hubs,
  // with a bound on the group: links are taken from the closest pair up
  // (Kruskal's order, so the result does not depend on the edges' order),
  // and a link that would make a group's longest member more than
  // kMaxFatEdgeLengthRatio times its shortest is skipped.
  const int e_count = static_cast<int>(g.edges.size());
  std::vector<int> parent(static_cast<std::size_t>(e_count));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<int> shortest(static_cast<std::size_t>(e_count)), longest(shortest.size());
  for (int e = 0; e < e_count; ++e) {
    const Edge& edge = g.edges[static_cast<std::size_t>(e)];
    shortest[static_cast<std::size_t>(e)] = longest[static_cast<std::size_t>(e)] =
        edge.end - edge.first - 1;
  }
  const auto by_hubs = edges_by_hubs(g.edges);
  std::size_t pairs_total = 0, pairs_done = 0;
  for (const auto& [key, members] : by_hubs)
    pairs_total += members.size() * (members.size() - 1) / 2;
  struct Link {
    double distance;
    int a, b;
  };
  std::vector<Link> candidates;
  for (const auto& [key, members] : by_hubs) {
    candidates.clear();
    for (std::size_t a = 0; a < members.size(); ++a) {
      for (std::size_t b = a + 1; b < members.size(); ++b) {
        ++pairs_done;
        auto d = links.distance(g.edges[static_cast<std::size_t>(members[a])],
                                g.edges[static_cast<std::size_t>(members[b])]);
        if (!d) return d.error();
        if (std::isfinite(*d)) candidates.push_back({*d, members[a], members[b]});
        if (pairs_done % 64 == 0) {
          const double x = static_cast<double>(pairs_done) / static_cast<double>(pairs_total);
          if (progress) progress(0.7 + 0.3 * x);
          if (stage) stage(kStageGrouping, x);
        }
      }
    }
    std::sort(candidates.begin(), candidates.end(), [](const Link& x, const Link& y) {
      return x.distance != y.distance ? x.distance < y.distance
                                      : std::pair(x.a, x.b) < std::pair(y.a, y.b);
    });
    for (const Link& l : candidates) {
      const int ra = find_root(parent, l.a), rb = find_root(parent, l.b);
      if (ra == rb) continue;
      const auto ua = static_cast<std::size_t>(ra), ub = static_cast<std::size_t>(rb);
      const int lo = std::min(shortest[ua], shortest[ub]), hi = std::max(longest[ua], longest[ub]);
      if (!within_length_ratio(lo, hi)) continue;
      parent[ua] = rb;
      shortest[ub] = lo;
      longest[ub] = hi;
    }
  }
  std::vector<int> label(static_cast<std::size_t>(e_count));
  for (int e = 0; e < e_count; ++e) label[static_cast<std::size_t>(e)] = find_root(parent, e);
  // The user's moves, in the order given.
  int next_label = e_count;
  for (const EdgeAssignment& a : g.assignments) {
    const int e = find_edge(g, a.clip, a.first, a.end);
    if (e < 0) continue;  // the edge no longer exists after the rebuild
    if (a.alone) {
      label[static_cast<std::size_t>(e)] = next_label++;
      continue;
    }
    const int w = find_edge(g, a.with_clip, a.with_first, a.with_end);
    if (w >= 0 &&
        g.edges[static_cast<std::size_t>(w)].from == g.edges[static_cast<std::size_t>(e)].from &&
        g.edges[static_cast<std::size_t>(w)].to == g.edges[static_cast<std::size_t>(e)].to)
      label[static_cast<std::size_t>(e)] = label[static_cast<std::size_t>(w)];
  }

  g.fat_edges.clear();
  std::map<int, int> fat_of_label;
  for (int e = 0; e < e_count; ++e) {
    auto [it, fresh] = fat_of_label.emplace(label[static_cast<std::size_t>(e)],
                                            static_cast<int>(g.fat_edges.size()));
    if (fresh)
      g.fat_edges.push_back({g.edges[static_cast<std::size_t>(e)].from,
                             g.edges[static_cast<std::size_t>(e)].to,
                             {},
                             {}});
    g.fat_edges[static_cast<std::size_t>(it->second)].members.push_back(e);
  }
  // Largest first: the main action of each hub pair comes first.
  std::stable_sort(g.fat_edges.begin(), g.fat_edges.end(), [](const FatEdge& a, const FatEdge& b) {
    return a.members.size() > b.members.size();
  });
  // The one rule for names (docs/graph.md): a rebuilt fat edge keeps the
  // name of the previous fat edge that shares the most edges with it, edges
  // told apart by clip and frames (hub numbers may shift when a hub goes).
  std::set<std::string> used_names;
  for (FatEdge& fe : g.fat_edges) {
    std::size_t best_overlap = 0;
    const FatEdge* best = nullptr;
    for (const FatEdge& old : previous_fat_edges) {
      if (old.name.empty() || used_names.count(old.name)) continue;
      std::size_t overlap = 0;
      for (int m : old.members) {
        if (m < 0 || static_cast<std::size_t>(m) >= previous_edges.size()) continue;
        const Edge& pe = previous_edges[static_cast<std::size_t>(m)];
        const int now = find_edge(g, pe.clip, pe.first, pe.end);
        if (now >= 0 && std::find(fe.members.begin(), fe.members.end(), now) != fe.members.end())
          ++overlap;
      }
      if (overlap > best_overlap) {
        best_overlap = overlap;
        best = &old;
      }
    }
    if (best) {
      fe.name = best->name;
      used_names.insert(fe.name);
    }
  }
  if (progress) progress(1.0);
  if (stage) stage(kStageGrouping, 1.0);
  return Ok{};
}

}  // namespace

Result<FatGraph> build_fat_graph(const PoseFeatures& f, const GraphBuildOptions& o,
                                 const FatGraph* previous) {
  auto refuse = [](std::string message, const char* field) -> Result<FatGraph> {
    return Error{"", 0, std::move(message), ErrorCode::kInvalidArgument, field};
  };
  // Written so that NaN fails each test.
  if (!(std::isfinite(o.pose_threshold) && o.pose_threshold > 0.0))
    return refuse("the pose threshold must be a positive number", "pose_threshold");
  if (!(std::isfinite(o.edge_threshold) && o.edge_threshold > 0.0))
    return refuse("the edge threshold must be a positive number", "edge_threshold");
  if (!(o.min_gap_s >= 0.0 && o.min_gap_s <= kMaxMinGapSeconds))
    return refuse("the minimum gap between matches must be between 0 and " +
                      std::to_string(static_cast<int>(kMaxMinGapSeconds)) + " s",
                  "min_gap_s");
  if (o.hubs < 0 || o.hubs > kMaxAutomaticHubs)
    return refuse(
        "the number of automatic hubs must be between 0 and " + std::to_string(kMaxAutomaticHubs),
        "hubs");
  if (o.min_matches && (*o.min_matches < kMinMatchesLeast || *o.min_matches > kMaxMinMatches))
    return refuse("the minimum match count must be between " + std::to_string(kMinMatchesLeast) +
                      " and " + std::to_string(kMaxMinMatches),
                  "min_matches");
  if (!o.mirror_clip.empty()) {
    if (o.mirror_clip.size() != static_cast<std::size_t>(f.clip_count()))
      return refuse("the mirror clips name " + std::to_string(o.mirror_clip.size()) +
                        " clips, the corpus has " + std::to_string(f.clip_count()),
                    "mirror_clip");
    for (int c = 0; c < f.clip_count(); ++c) {
      const int p = o.mirror_clip[static_cast<std::size_t>(c)];
      if (p < 0) continue;
      auto frames = [&](int x) { return f.clip_first(x + 1) - f.clip_first(x); };
      if (p >= f.clip_count() || p == c || o.mirror_clip[static_cast<std::size_t>(p)] != c ||
          frames(p) != frames(c))
        return refuse("clip " + std::to_string(c) + "'s mirror clip " + std::to_string(p) +
                          " is not a clip of the same length that names it back",
                      "mirror_clip");
    }
  }
  const double pose_threshold = o.pose_threshold;
  const double edge_threshold = o.edge_threshold;
  const int min_matches = o.min_matches.value_or(kDefaultMinMatches);
  const int gap = std::max(1, static_cast<int>(std::lround(o.min_gap_s / f.frame_time())));
  for (int b : o.base_frames)
    if (b < 0 || b >= f.frame_count())
      return Error{"", 0,
                   "base frame " + std::to_string(b) + " is outside the corpus (0.." +
                       std::to_string(f.frame_count() - 1) + ")",
                   ErrorCode::kInvalidArgument, "base_frames"};

  RowScan scan;
  if (o.stage_progress) o.stage_progress(kStageMatchSearch, 0.0);
  if (auto s = scan_rows(f, pose_threshold, gap, o.match_contacts, o.progress, o.stage_progress,
                         o.pool, scan);
      !s)
    return s.error();
  if (o.stage_progress) o.stage_progress(kStageHubChoice, 0.0);
  SegmentLinks links(f, edge_threshold);

  FatGraph g;
  g.pose_threshold = pose_threshold;
  TakenFrames taken(f, gap);
  // Frames inside a blendable fat edge's segment (filled by the automatic
  // search below): an automatic hub after the first does not match there.
  std::vector<char> covered(static_cast<std::size_t>(f.frame_count()), 0);
  // Whether a frame may join a new hub's match set.
  auto free_for = [&](bool user) {
    return
        [&, user](int m) { return !taken(m) && (user || !covered[static_cast<std::size_t>(m)]); };
  };
  auto push_hub = [&](Hub h) {
    if (previous)
      for (const Hub& p : previous->hubs)
        if (p.base == h.base) {
          h.matches = apply_hand_edits(std::move(h.matches), p);
          h.added = p.added;
          h.removed = p.removed;
        }
    for (int m : h.matches) taken.take(m);
    g.hubs.push_back(std::move(h));
  };
  auto add_hub = [&](int base, bool user) {
    Hub h;
    h.base = base;
    h.user_base = user;
    const auto free = free_for(user);
    for (int m : scan.matches[static_cast<std::size_t>(base)])
      if (m == base || free(m)) h.matches.push_back(m);
    push_hub(std::move(h));
  };
  // An automatic hub and its mirror image, with match sets that are each
  // other's mirror images frame for frame: a match stays when its mirror
  // frame is free too and is not within the gap of one of the hub's own
  // matches (such a frame is a pose between the two). Every edge then has
  // its mirror image. A pose whose mirror image it matches as often as not
  // (a sparring stance the fighter switches) is its own mirror image: false,
  // and no hub is added.
  auto add_mirrored_hubs = [&](int base, int mirror_base) {
    Hub h, m;
    h.base = base;
    m.base = mirror_base;
    TakenFrames own(f, gap);
    const auto free = free_for(false);
    std::vector<int> candidates;
    for (int x : scan.matches[static_cast<std::size_t>(base)])
      if (x == base || free(x)) candidates.push_back(x);
    for (int x : candidates) own.take(x);
    std::size_t between = 0;
    for (int x : candidates) {
      const int y = mirror_frame(f, o.mirror_clip, x);
      if (x != base && y >= 0 && (own(y) || !free(y))) {
        ++between;
        continue;
      }
      h.matches.push_back(x);
      if (y >= 0) m.matches.push_back(y);
    }
    if (static_cast<double>(between) > kMirrorHubSelfShare * static_cast<double>(candidates.size()))
      return false;
    std::sort(m.matches.begin(), m.matches.end());
    push_hub(std::move(h));
    push_hub(std::move(m));
    return true;
  };
  for (int b : o.base_frames) add_hub(b, true);

  // Automatic hubs. With --hubs N the search follows the paper: the next hub
  // is the frame with the most matches among frames no hub matches yet. Left
  // to itself (no --hubs) it also skips frames that already lie inside a
  // blendable fat edge (one with two or more segments), and takes none of
  // its matches there: on walking data any phase would otherwise make a
  // second hub that only cuts every cycle in two (in a corpus of short takes
  // the takes' ends are enough to qualify such a hub), while on kicks the
  // stance the kicks return to is still found.
  const bool automatic = o.hubs == 0;
  const int automatic_limit = automatic ? kMostHubsFound : o.hubs;
  TakenFrames rejected(f, gap);  // near hubs the search tried and dropped
  double main_share = 0.0;       // of the motion in the largest part, with the hubs so far
  int min_count = min_matches;
  for (int k = 0; k < automatic_limit; ++k) {
    if (automatic && !g.hubs.empty()) {
      auto c = frames_in_blendable_fat_edges(f, g.hubs, links);
      if (!c) return c.error();
      covered = std::move(*c);
    }
    if (o.stage_progress)
      o.stage_progress(kStageHubChoice, static_cast<double>(k) / automatic_limit);
    auto usable = [&](int t) { return !taken(t) && !covered[static_cast<std::size_t>(t)]; };
    int best = -1;
    std::size_t best_count = 0;
    double best_mean = 0.0;
    for (int b = 0; b < f.frame_count(); ++b) {
      if (!usable(b) || rejected(b)) continue;
      std::size_t count = 0;
      for (int m : scan.matches[static_cast<std::size_t>(b)]) count += usable(m) ? 1 : 0;
      const double mean = scan.mean_distance[static_cast<std::size_t>(b)];
      if (count > best_count || (count == best_count && count > 0 && mean < best_mean)) {
        best = b;
        best_count = count;
        best_mean = mean;
      }
    }
    if (best < 0 || static_cast<int>(best_count) < min_count) break;
    const std::size_t hubs_before = g.hubs.size();
    // With mirror_clip, the hub's mirror image comes with it (the same frame
    // of the mirrored clip) unless the pose is its own mirror image; the
    // pair counts twice towards the hubs asked for.
    const int mirror = mirror_frame(f, o.mirror_clip, best);
    const bool paired =
        mirror >= 0 && taken.free(mirror) && !covered[static_cast<std::size_t>(mirror)] &&
        g.hubs.size() + 2 <= o.base_frames.size() + static_cast<std::size_t>(automatic_limit) &&
        add_mirrored_hubs(best, mirror);
    if (!paired) add_hub(best, false);
    // Left to itself, the search keeps a later hub only if it joins the
    // largest strongly connected part, once that part holds most of the
    // motion: a hub the character can reach but never leave (or never
    // reach) then only takes motion away from the loop it plays in. While
    // no part holds most of the motion (short takes that rarely close a
    // cycle) there is no such loop to protect, and the hub stays. A dropped
    // hub's frames are not tried again.
    if (automatic && hubs_before > 0 && main_share >= kMainPartShare) {
      FatGraph trial = g;
      // The DTW decisions are the cached ones (links), so this costs little.
      if (auto s = group_edges(f, trial, edge_threshold, {}, {}, links); !s) return s.error();
      const std::vector<GraphPart> parts = strongly_connected_parts(trial, f.frame_count());
      bool joins = !parts.empty();
      for (std::size_t added = hubs_before; added < g.hubs.size() && joins; ++added)
        joins =
            std::binary_search(parts[0].hubs.begin(), parts[0].hubs.end(), static_cast<int>(added));
      if (!joins) {
        for (std::size_t added = hubs_before; added < g.hubs.size(); ++added)
          for (int m : g.hubs[added].matches) rejected.take(m);
        g.hubs.resize(hubs_before);
        taken.clear();
        for (const Hub& h : g.hubs)
          for (int m : h.matches) taken.take(m);
        continue;
      }
    }
    {
      FatGraph now = g;
      if (auto s = group_edges(f, now, edge_threshold, {}, {}, links); !s) return s.error();
      const std::vector<GraphPart> parts = strongly_connected_parts(now, f.frame_count());
      main_share = parts.empty() ? 0.0 : parts[0].share;
    }
    // Without an explicit --min-matches, a later hub must be worth a fifth
    // of the first: a handful of clip starts is not a hub.
    if (automatic && !o.min_matches && hubs_before == 0)
      min_count =
          std::max(min_count, static_cast<int>(std::ceil(
                                  kLaterHubShare * static_cast<double>(g.hubs[0].matches.size()))));
  }
  if (o.stage_progress) o.stage_progress(kStageHubChoice, 1.0);
  if (previous) {
    // Handed to the grouping so that fat-edge names and moves carry over.
    g.assignments = previous->assignments;
    g.edges = previous->edges;
    g.fat_edges = previous->fat_edges;
  }
  if (auto s = group_edges(f, g, edge_threshold, o.progress, o.stage_progress, links); !s)
    return s.error();
  return g;
}

}  // namespace fg
