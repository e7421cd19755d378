// Parameterize mode's drawing (ImGui and the 3D scene) over ParamModel: the
// choices of edge, joint and time, the running state, the space's figure
// (parameter_figure.h, the same geometry as `fatgraph param`'s picture)
// with the picked and the landing points, the weight sliders; in 3D the
// character playing the edge, the samples, the target and the landing point.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "fatgraph/offline/parameter_figure.h"
#include "param_model.h"
#include "renderer.h"
#include "viewer_script.h"

namespace fg::viewer {

class ParamView {
 public:
  // The tab's contents, inside an ImGui window.
  void draw(ParamModel& model);
  // Each frame while the mode is shown: starts the first run, installs a
  // finished one; `block` (scripted runs) waits for a run so runs repeat.
  void update(ParamModel& model, float dt, bool block);
  // The 3D scene: character, samples (grey), the plane's axes (green
  // beads), target (red), landing (green).
  void add_scene(ParamModel& model, Renderer& renderer) const;
  // The point the camera follows: between the character and the samples.
  Vec3 focus(const ParamModel& model) const;

 private:
  void figure(ParamModel& model);
  void weights(ParamModel& model);

  ParameterFigure figure_;
  int figure_installs_ = -1;
  std::vector<float> sliders_;
  float time_slider_ = 0.0f;
  bool editing_time_ = false;
};

// A script's param-* event (viewer_script.h). Errors (an edge without a
// space, an unknown joint, weights of the wrong count) go to stderr.
void apply_param_event(ParamModel& model, const ViewerEvent& event);

// The mode's state for --report.
nlohmann::json param_report(const ParamModel& model);

}  // namespace fg::viewer
