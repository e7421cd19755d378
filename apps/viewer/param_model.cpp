#include "param_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "fatgraph/runtime/parameter_space.h"

namespace fg::viewer {

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

ParamModel::ParamModel(const rt::Asset& asset) : base_(&asset) {
  for (int e = 0; e < static_cast<int>(asset.fat_edges().size()); ++e)
    if (asset.fat_edges()[static_cast<std::size_t>(e)].member_count >= 2) edges_.push_back(e);
  std::stable_sort(edges_.begin(), edges_.end(), [&](int a, int b) {
    return asset.fat_edges()[static_cast<std::size_t>(a)].member_count >
           asset.fat_edges()[static_cast<std::size_t>(b)].member_count;
  });
  if (!edges_.empty()) edge_ = edges_[0];
}

ParamModel::~ParamModel() { wait(); }

bool ParamModel::set_edge(int fat_edge) {
  if (std::find(edges_.begin(), edges_.end(), fat_edge) == edges_.end()) return false;
  if (fat_edge != edge_) options_.time = -1.0;  // another edge's time makes no sense here
  edge_ = fat_edge;
  return true;
}

bool ParamModel::set_joint(int joint) {
  if (joint < -1 || joint >= base_->joint_count()) return false;
  options_.joint = joint;
  return true;
}

int ParamModel::reference_frames() const {
  return edge_ < 0 ? 0 : base_->reference_segment(edge_).frame_count;
}

bool ParamModel::set_time(double reference_frame) {
  if (!std::isfinite(reference_frame) || reference_frame > reference_frames() - 1) return false;
  options_.time = reference_frame < 0.0 ? -1.0 : reference_frame;
  return true;
}

void ParamModel::start() {
  wait();
  if (edge_ < 0) {
    error_ = "no fat edge has two members: nothing to parameterize";
    return;
  }
  error_.clear();
  started_ = now_seconds();
  // The worker reads the base asset only (nothing writes it) and copies of
  // the choices; the result is installed on the UI thread by poll().
  running_ = std::async(std::launch::async, [asset = base_, edge = edge_, o = options_] {
    return parameterize_edge(*asset, edge, o);
  });
}

double ParamModel::seconds_working() const { return busy() ? now_seconds() - started_ : 0.0; }

bool ParamModel::poll() {
  if (!running_.valid() || running_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return false;
  Result<Parameterization> r = running_.get();
  if (!r) {
    error_ = r.error().to_string();
    return true;
  }
  install(std::move(*r));
  return true;
}

void ParamModel::wait() {
  if (!running_.valid()) return;
  running_.wait();
  poll();
}

void ParamModel::install(Parameterization p) {
  // A parameterization of base_ made here always fits it; should it not,
  // the error is shown and the old space stays.
  Result<rt::Asset> installed = with_parameterization(*base_, p, "the parameterization");
  if (!installed) {
    error_ = installed.error().to_string();
    return;
  }
  played_ = std::make_unique<rt::Asset>(std::move(*installed));
  result_ = std::move(p);
  ++installs_;
  weights_.assign(
      static_cast<std::size_t>(played_->fat_edges()[static_cast<std::size_t>(edge_)].member_count),
      0.0f);
  pick({0.0f, 0.0f});  // the samples' mean
}

void ParamModel::pick(rt::PlanePoint p) {
  if (!result_ || !std::isfinite(p.a) || !std::isfinite(p.b)) return;
  const rt::ParameterSpace* s = rt::find_parameter_space(*played_, result_->space.fat_edge);
  float u = 0.0f, v = 0.0f;
  rt::plane_to_control(*s, p, u, v);
  u = std::clamp(u, -1.0f, 1.0f);
  v = std::clamp(v, -1.0f, 1.0f);
  picked_ = rt::control_to_plane(*s, u, v);
  picked_reachable_ = rt::is_reachable(*played_, *s, *picked_);
  rt::control_weights(*played_, *s, u, v, weights_);
  replay();
}

bool ParamModel::set_weights(std::vector<float> weights) {
  if (!result_ || weights.size() != weights_.size()) return false;
  const float lowest =
      options_.extrapolate ? -static_cast<float>(options_.extrapolation_bound) : 0.0f;
  float sum = 0.0f;
  for (float w : weights) {
    if (!std::isfinite(w) || w < lowest) return false;
    sum += w;
  }
  if (!(sum > 1e-6f)) return false;
  for (float& w : weights) w /= sum;
  weights_ = std::move(weights);
  picked_.reset();
  picked_reachable_ = false;
  replay();
  return true;
}

Vec3 ParamModel::target() const {
  if (!result_ || !picked_) return {};
  return rt::plane_to_position(result_->space, *picked_);
}

float ParamModel::miss() const { return picked_ ? length(landing_ - target()) : 0.0f; }

void ParamModel::replay() {
  const rt::ParameterSpace& s = result_->space;
  if (auto r = reached_position(*played_, s.fat_edge, weights_, s.joint, s.time)) {
    landing_ = *r;
    landing_plane_ = rt::position_to_plane(s, landing_, &landing_off_plane_);
  }
  restart();
}

void ParamModel::restart() {
  const rt::ParameterSpace& s = result_->space;
  // The same player as the sampler's (parameterize.cpp's edge_player):
  // no inertialization, extrapolated blends allowed.
  rt::CharacterOptions o;
  o.start_edge = s.fat_edge;
  o.inertialization_halflife = 0.0f;
  o.blend_iterations = 2;
  o.max_negative_weight = 1.0f;
  auto c = rt::Character::create(*played_, o);
  if (!c || !c->set_weights(s.fat_edge, weights_)) {
    character_.reset();
    return;
  }
  character_ = std::make_unique<rt::Character>(std::move(*c));
  character_edge_ = character_->edges_started();
}

void ParamModel::update(float dt) {
  poll();
  if (!character_) return;
  character_->update(dt);
  if (character_->edges_started() != character_edge_) restart();  // loop the edge
}

}  // namespace fg::viewer
