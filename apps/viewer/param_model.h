// Parameterize mode without the drawing (issue 11; Shin & Oh section 4): a
// fat edge, a joint and a time instance chosen (automatic by default), the
// offline parameterization run off the UI thread, and the space's use: a
// point picked in it gives the grid's weights, or weights edited directly
// give the point where the joint lands; either plays the edge with the run
// time's own Character from the edge's start at the origin facing +Z, so
// the start frame of parameterize.h is the world frame.
#pragma once

#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fatgraph/offline/parameterize.h"
#include "fatgraph/runtime/character.h"

namespace fg::viewer {

class ParamModel {
 public:
  // `asset` must outlive the model; the model parameterizes a copy of it.
  explicit ParamModel(const rt::Asset& asset);
  ~ParamModel();
  ParamModel(const ParamModel&) = delete;
  ParamModel& operator=(const ParamModel&) = delete;

  const rt::Asset& asset() const { return *base_; }
  // Fat edges with two members or more (the ones that have a space), largest first.
  const std::vector<int>& edges() const { return edges_; }

  // Choices for the next run; -1 = automatic (parameterize.h's choice).
  // False for an edge without a space or a joint or time out of range.
  bool set_edge(int fat_edge);
  bool set_joint(int joint);
  bool set_time(double reference_frame);
  int edge() const { return edge_; }
  int chosen_joint() const { return options_.joint; }
  double chosen_time() const { return options_.time; }
  ParameterizeOptions& options() { return options_; }
  const ParameterizeOptions& options() const { return options_; }
  int reference_frames() const;  // of the chosen edge

  // Runs the parameterization on a worker thread; a run already going is
  // waited for first. poll() installs a finished run (true when it did);
  // wait() blocks until then.
  void start();
  bool busy() const { return running_.valid(); }
  bool poll();
  void wait();
  double seconds_working() const;
  const std::string& error() const { return error_; }

  // The finished space (null before the first run ends or after an error),
  // and the asset it is installed in.
  const Parameterization* space() const { return result_ ? &*result_ : nullptr; }
  const rt::Asset& played_asset() const { return played_ ? *played_ : *base_; }
  // Counts the spaces installed (so views know when to redraw theirs).
  int installs() const { return installs_; }

  // Picks plane point p: its control's grid weights (parameter_space.h's
  // control_weights; a point outside the box is clamped to it).
  void pick(rt::PlanePoint p);
  // Weights edited directly (member count, normalised; negative ones only
  // down to the space's extrapolation bound). False when refused.
  bool set_weights(std::vector<float> weights);
  const std::vector<float>& weights() const { return weights_; }
  bool has_pick() const { return picked_.has_value(); }
  rt::PlanePoint picked() const { return picked_.value_or(rt::PlanePoint{}); }
  bool picked_reachable() const { return picked_reachable_; }

  // Where the joint lands with the weights at the space's time, played as
  // the sampler plays (reached_position), in the start frame = world, and
  // its plane point and distance off the plane.
  Vec3 landing() const { return landing_; }
  rt::PlanePoint landing_plane() const { return landing_plane_; }
  float landing_off_plane() const { return landing_off_plane_; }
  // The picked point in 3D (on the plane); the distance from the landing
  // point to it (metres; 0 without a pick).
  Vec3 target() const;
  float miss() const;

  // The character playing the edge with the weights, looping from the
  // edge's start (null before a space is installed).
  const rt::Character* character() const { return character_.get(); }
  rt::Character* character() { return character_.get(); }
  void update(float dt);

 private:
  void install(Parameterization p);
  void replay();   // the landing point of weights_, then restart()
  void restart();  // a fresh character playing the edge with weights_

  const rt::Asset* base_;
  std::unique_ptr<rt::Asset> played_;
  std::vector<int> edges_;
  int edge_ = -1;
  ParameterizeOptions options_;
  std::future<Result<Parameterization>> running_;
  double started_ = 0.0;
  std::string error_;
  std::optional<Parameterization> result_;
  std::vector<float> weights_;
  std::optional<rt::PlanePoint> picked_;
  bool picked_reachable_ = false;
  Vec3 landing_{};
  rt::PlanePoint landing_plane_{};
  float landing_off_plane_ = 0.0f;
  std::unique_ptr<rt::Character> character_;
  std::uint64_t character_edge_ = 0;
  int installs_ = 0;
};

}  // namespace fg::viewer
