#include "fatgraph/offline/graph_parts.h"

#include <algorithm>
#include <functional>

#include "fatgraph/core/assert.h"

namespace fg {

std::vector<int> strongly_connected_components(int nodes,
                                               const std::vector<std::pair<int, int>>& arcs) {
  std::vector<std::vector<int>> out(static_cast<std::size_t>(nodes));
  for ([[maybe_unused]] auto [a, b] : arcs)
    FG_ASSERT(a >= 0 && a < nodes && b >= 0 && b < nodes, "an arc's ends must be nodes");
  for (auto [a, b] : arcs) out[static_cast<std::size_t>(a)].push_back(b);
  std::vector<int> index(static_cast<std::size_t>(nodes), -1), low(index.size()),
      comp(index.size(), -1);
  std::vector<int> stack;
  std::vector<bool> on_stack(index.size(), false);
  int next_index = 0, components = 0;
  // Tarjan (1972). Hub graphs are small (at most a few dozen hubs), so the
  // recursion is shallow.
  std::function<void(int)> visit = [&](int v) {
    const auto u = static_cast<std::size_t>(v);
    index[u] = low[u] = next_index++;
    stack.push_back(v);
    on_stack[u] = true;
    for (int w : out[u]) {
      const auto x = static_cast<std::size_t>(w);
      if (index[x] < 0) {
        visit(w);
        low[u] = std::min(low[u], low[x]);
      } else if (on_stack[x]) {
        low[u] = std::min(low[u], index[x]);
      }
    }
    if (low[u] == index[u]) {
      for (;;) {
        const int w = stack.back();
        stack.pop_back();
        on_stack[static_cast<std::size_t>(w)] = false;
        comp[static_cast<std::size_t>(w)] = components;
        if (w == v) break;
      }
      ++components;
    }
  };
  for (int v = 0; v < nodes; ++v)
    if (index[static_cast<std::size_t>(v)] < 0) visit(v);
  return comp;
}

std::vector<GraphPart> strongly_connected_parts(const FatGraph& g, long long corpus_frames) {
  const int hubs = static_cast<int>(g.hubs.size());
  std::vector<std::pair<int, int>> arcs;
  for (const FatEdge& e : g.fat_edges)
    if (e.from >= 0 && e.from < hubs && e.to >= 0 && e.to < hubs) arcs.emplace_back(e.from, e.to);
  const std::vector<int> comp = strongly_connected_components(hubs, arcs);
  const int count = hubs == 0 ? 0 : *std::max_element(comp.begin(), comp.end()) + 1;
  std::vector<GraphPart> parts(static_cast<std::size_t>(count));
  for (int h = 0; h < hubs; ++h)
    parts[static_cast<std::size_t>(comp[static_cast<std::size_t>(h)])].hubs.push_back(h);
  for (std::size_t k = 0; k < g.fat_edges.size(); ++k) {
    const FatEdge& e = g.fat_edges[k];
    if (e.from < 0 || e.from >= hubs || e.to < 0 || e.to >= hubs) continue;
    const int c = comp[static_cast<std::size_t>(e.from)];
    if (c != comp[static_cast<std::size_t>(e.to)]) continue;
    GraphPart& p = parts[static_cast<std::size_t>(c)];
    p.fat_edges.push_back(static_cast<int>(k));
    for (int m : e.members) {
      if (m < 0 || static_cast<std::size_t>(m) >= g.edges.size()) continue;
      ++p.segments;
      // All but the end hub frame, which the next segment of a chain starts on.
      const Edge& edge = g.edges[static_cast<std::size_t>(m)];
      p.frames += edge.end - 1 - edge.first;
    }
  }
  std::erase_if(parts, [](const GraphPart& p) { return p.fat_edges.empty(); });
  for (GraphPart& p : parts)
    p.share = corpus_frames > 0 ? static_cast<double>(p.frames) / static_cast<double>(corpus_frames)
                                : 0.0;
  std::stable_sort(parts.begin(), parts.end(), [](const GraphPart& a, const GraphPart& b) {
    return a.frames > b.frames || (a.frames == b.frames && a.segments > b.segments);
  });
  return parts;
}

}  // namespace fg
