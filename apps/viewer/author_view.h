// Author mode's drawing (ImGui): the panel inside the mode tab (thresholds
// with Rebuild, hubs with their base and match set, fat edges to move the
// selected edge into or to rename, Save) and one timeline per clip in a
// window along the bottom (the paper's Figure 1: segments coloured by fat
// edge, hub frames marked). Every change goes through AuthorModel.
//
// Mouse on a timeline: left click or drag scrubs (and selects the edge
// under the mouse); dragging a match mark of the selected hub moves that
// match; right click adds a match of the selected hub there, or removes the
// match under the mouse.
#pragma once

#include <array>
#include <vector>

#include "author_model.h"

namespace fg::viewer {

// Segment colour of fat edge k (-1: no fat edge), as RGBA bytes packed the
// way ImGui's IM_COL32 packs them; a hub's mark colour.
unsigned fat_edge_colour(int fat_edge);
unsigned hub_colour(int hub);

// Where a clip's timeline was drawn (window pixels), for scripted clicks.
struct TimelineRow {
  int clip = 0;
  float x = 0.0f, y = 0.0f, width = 0.0f, height = 0.0f;
};

class AuthorView {
 public:
  // The tab's contents, drawn into the current ImGui window.
  void panel(AuthorModel& model);
  // The timelines window along the bottom of the display.
  void timelines(AuthorModel& model);
  // The rows of the last timelines() call.
  const std::vector<TimelineRow>& rows() const { return rows_; }

 private:
  // Threshold sliders, initialised from the project on first use.
  bool thresholds_read_ = false;
  float pose_threshold_ = 0.0f, edge_threshold_ = 0.0f;
  // A match mark being dragged: clip and local frame it started at (-1: none).
  int drag_clip_ = -1, drag_from_ = -1;
  std::array<char, 64> name_{};
  std::vector<TimelineRow> rows_;
};

}  // namespace fg::viewer
