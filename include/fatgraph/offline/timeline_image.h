// The timeline picture of an authored graph, in the manner of Shin & Oh's
// Figure 1: one horizontal bar per clip on a shared time scale, segments
// coloured by fat edge, hub frames as ticks coloured by hub. The picture
// carries its own labels (clip names beside the bars, a time axis in
// seconds, a legend naming every hub and fat edge with its size), because
// people read pictures without a side file. Drawn with cairo as PNG or SVG.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/offline/clip_label.h"
#include "fatgraph/offline/fat_graph.h"

namespace fg {

struct TimelineOptions {
  int width = 1600;     // pixels (PNG) or points (SVG) of the whole picture, 320..16384
  int bar_height = 16;  // per clip bar, 2..200
  int spacing = 10;     // between bars, 0..200
  double fps = 30.0;    // frames per second of the graph's frames (> 0), for the axis
};

// Colour of fat edge k (fat edges of one segment share a grey) and of hub h,
// so that text reports can name them.
std::array<unsigned char, 3> fat_edge_colour(const FatGraph& graph, int k);
std::array<unsigned char, 3> hub_colour(int h);

// Where everything goes, computed apart from the drawing so that it can be
// tested. Coordinates in pixels from the top left.
struct TimelineLayout {
  struct Tick {
    double x = 0.0;
    std::string label;  // "0 s", "2.5 s", "1 min 30 s"
  };
  struct LegendEntry {
    std::array<unsigned char, 3> colour{};
    bool hub = false;  // a hub (tick mark) or a fat edge (swatch)
    double x = 0.0, y = 0.0;
    std::string text;  // "hub 0: base 144_03:205, 20 matches", "fat edge 0 'walk': ..."
  };
  int width = 0, height = 0;
  double plot_left = 0.0, plot_right = 0.0;  // where frame 0 and the longest clip's end lie
  double px_per_frame = 0.0;
  std::vector<double> bar_top;      // per clip
  std::vector<std::string> names;   // per clip, cut to fit the label column
  double axis_y = 0.0;              // the time axis's line
  std::vector<Tick> ticks;          // seconds from each clip's start
  std::vector<LegendEntry> legend;  // hubs first, then fat edges
};

// Precondition: `clips` frames sum to the graph's frame count (every frame
// the graph names is inside a clip); the options inside their ranges.
TimelineLayout layout_timeline(const std::vector<ClipLabel>& clips, const FatGraph& graph,
                               const TimelineOptions& options = {});

// Writes the picture atomically; ".svg" gives SVG, any other name PNG.
// Errors: options out of range, or the file cannot be written.
Status write_timeline(const std::string& path, const std::vector<ClipLabel>& clips,
                      const FatGraph& graph, const TimelineOptions& options = {});

}  // namespace fg
