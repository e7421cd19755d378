// The strongly connected parts of a fat graph's hub graph (hubs as nodes,
// fat edges as arcs). A character can play forever only inside one: from a
// hub outside the largest part it may reach hubs it can never leave. build
// and report state the parts; the compiler keeps the largest.
#pragma once

#include <utility>
#include <vector>

#include "fatgraph/offline/fat_graph.h"

namespace fg {

// Strongly connected components of a directed graph of `nodes` nodes given by
// its arcs (from, to): component index per node (Tarjan's algorithm).
// Precondition: every arc's ends are in [0, nodes).
std::vector<int> strongly_connected_components(int nodes,
                                               const std::vector<std::pair<int, int>>& arcs);

struct GraphPart {
  std::vector<int> hubs;       // sorted
  std::vector<int> fat_edges;  // those with both ends in the part, sorted
  int segments = 0;            // member segments of those fat edges
  long long frames = 0;        // frames those segments span (each edge's end - 1 - first)
  double share = 0.0;          // frames / the corpus's frames
};

// The parts that hold at least one fat edge, the largest share first (ties:
// more segments first). `corpus_frames` > 0 scales the shares. Hubs on no
// cycle belong to no part.
std::vector<GraphPart> strongly_connected_parts(const FatGraph& graph, long long corpus_frames);

}  // namespace fg
