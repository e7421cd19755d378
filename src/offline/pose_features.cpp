#include "fatgraph/offline/pose_features.h"

#include <algorithm>
#include <cmath>

#include "fatgraph/core/body_root.h"
#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/forward_kinematics.h"
#include "fatgraph/offline/foot_contacts.h"

namespace fg {

std::vector<double> default_joint_weights(const Skeleton& skeleton) {
  std::vector<double> w(static_cast<std::size_t>(skeleton.joint_count()), 1.0);
  for (int j = 1; j < skeleton.joint_count(); ++j) {
    const auto k = static_cast<std::size_t>(j);
    const bool animated =
        k < skeleton.has_position_channels.size() && skeleton.has_position_channels[k];
    if (skeleton.parents[k] >= 0 && !animated && length(skeleton.offsets[k]) < 1e-3f) w[k] = 0.0;
  }
  return w;
}

std::vector<double> default_joint_weights(std::span<const Motion* const> clips) {
  std::vector<double> w = default_joint_weights(clips[0]->skeleton);
  std::vector<bool> fixed_everywhere(w.size(), true);
  for (const Motion* m : clips) {
    const std::vector<bool> fixed = joints_fixed_in_world(*m);
    for (std::size_t j = 0; j < w.size(); ++j)
      fixed_everywhere[j] = fixed_everywhere[j] && fixed[j];
  }
  for (std::size_t j = 0; j < w.size(); ++j)
    if (fixed_everywhere[j]) w[j] = 0.0;
  return w;
}

int PoseFeatures::clip_of(int f) const { return clip_of_[static_cast<std::size_t>(f)]; }

int PoseFeatures::window_start(int f) const {
  const int c = clip_of(f);
  const int first = clip_first(c);
  const int last_start = clip_first(c + 1) - window_;
  return std::clamp(f - (window_ - 1) / 2, first, last_start);
}

Result<PoseFeatures> PoseFeatures::build(std::span<const Motion* const> clips,
                                         const PoseFeatureOptions& options) {
  const std::string who = "pose features";
  if (clips.empty()) return Error{who, 0, "no clips"};
  PoseFeatures pf;
  const Motion& m0 = *clips[0];
  pf.joints_ = m0.joint_count();
  pf.frame_time_ = m0.frame_time;
  for (const Motion* m : clips) {
    const std::string name = m->source.empty() ? who : m->source;
    if (m->frame_count <= 0) return Error{name, 0, "clip has no frames"};
    if (m->joint_count() != pf.joints_)
      return Error{name, 0,
                   "clip has " + std::to_string(m->joint_count()) + " joints, the first clip " +
                       std::to_string(pf.joints_) + " (one skeleton per corpus)"};
    if (std::abs(m->frame_time - pf.frame_time_) > 1e-6 * pf.frame_time_)
      return Error{name, 0,
                   "clip runs at " + std::to_string(m->fps()) + " fps, the first clip at " +
                       std::to_string(m0.fps()) + " fps (resample the clips to one rate on import)",
                   ErrorCode::kInvalidArgument, "fps"};
  }
  if (options.window && *options.window < 1)
    return Error{who, 0, "the window must be at least 1 frame", ErrorCode::kInvalidArgument,
                 "window"};
  pf.window_ = options.window.value_or(std::max(1, static_cast<int>(std::lround(m0.fps() / 3.0))));
  if (pf.window_ > kMaxWindowFrames)
    return Error{who, 0,
                 "window of " + std::to_string(pf.window_) + " frames is longer than the " +
                     std::to_string(kMaxWindowFrames) + " the distance engine supports",
                 ErrorCode::kInvalidArgument, "window"};
  if (options.height &&
      !(*options.height >= kMinCharacterHeight && *options.height <= kMaxCharacterHeight))
    return Error{who, 0, "the character height must be between 0.001 and 1000 metres",
                 ErrorCode::kInvalidArgument, "height"};

  pf.weights_ =
      options.joint_weights.empty() ? default_joint_weights(clips) : options.joint_weights;
  if (static_cast<int>(pf.weights_.size()) != pf.joints_)
    return Error{who, 0,
                 "expected " + std::to_string(pf.joints_) + " joint weights, got " +
                     std::to_string(pf.weights_.size())};
  for (int j = 0; j < pf.joints_; ++j) {
    const double w = pf.weights_[static_cast<std::size_t>(j)];
    if (!std::isfinite(w) || w < 0.0) return Error{who, 0, "joint weights must be finite and >= 0"};
    if (w > 0.0) pf.used_.push_back(j);
  }
  if (pf.used_.empty()) return Error{who, 0, "every joint weight is zero"};

  pf.clip_first_.push_back(0);
  std::vector<double> heights;
  for (const Motion* m : clips) {
    if (m->frame_count < pf.window_)
      return Error{m->source.empty() ? who : m->source, 0,
                   "clip has " + std::to_string(m->frame_count) +
                       " frames, fewer than the window of " + std::to_string(pf.window_) +
                       " (use a smaller window: metric.window in a project)",
                   ErrorCode::kInvalidArgument, "window"};
    pf.clip_first_.push_back(pf.clip_first_.back() + m->frame_count);
    heights.push_back(measure_height(*m));
  }
  pf.frames_ = pf.clip_first_.back();
  if (options.height) {
    pf.height_ = *options.height;
  } else {
    std::nth_element(heights.begin(),
                     heights.begin() + static_cast<std::ptrdiff_t>(heights.size() / 2),
                     heights.end());
    pf.height_ = heights[heights.size() / 2];
    if (!(pf.height_ > 0.0))
      return Error{who, 0, "cannot measure the character's height; give it explicitly"};
  }

  const auto J = static_cast<std::size_t>(pf.joints_);
  const auto N = static_cast<std::size_t>(pf.frames_);
  pf.positions_.resize(N * J);
  pf.clip_of_.resize(N);
  {
    std::vector<Transform> scratch(J);
    for (std::size_t c = 0; c < clips.size(); ++c) {
      const auto first = static_cast<std::size_t>(pf.clip_first_[c]);
      global_positions(*clips[c],
                       std::span<Vec3>(pf.positions_.data() + first * J,
                                       static_cast<std::size_t>(clips[c]->frame_count) * J),
                       scratch);
      std::fill(pf.clip_of_.begin() + static_cast<std::ptrdiff_t>(first),
                pf.clip_of_.begin() + pf.clip_first_[c + 1], static_cast<int>(c));
    }
  }

  const std::size_t K = pf.used_.size();
  Frames& fr = pf.f_;
  fr.uvt.resize(N * 3 * K);
  fr.cx.resize(N);
  fr.cy.resize(N);
  fr.cz.resize(N);
  fr.a.resize(N);
  std::vector<double> sw(K);
  fr.weight_sum = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    const double w = pf.weights_[static_cast<std::size_t>(pf.used_[k])];
    sw[k] = std::sqrt(w);
    fr.weight_sum += w;
  }
  for (std::size_t f = 0; f < N; ++f) {
    double sx = 0.0, sy = 0.0, sz = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
      const Vec3 p = pf.positions_[f * J + static_cast<std::size_t>(pf.used_[k])];
      const double w = sw[k] * sw[k];
      sx += w * p.x;
      sy += w * p.y;
      sz += w * p.z;
    }
    const double cx = sx / fr.weight_sum, cy = sy / fr.weight_sum, cz = sz / fr.weight_sum;
    fr.cx[f] = cx;
    fr.cy[f] = cy;
    fr.cz[f] = cz;
    float* uvt = fr.uvt.data() + f * 3 * K;
    double a = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
      const Vec3 p = pf.positions_[f * J + static_cast<std::size_t>(pf.used_[k])];
      const auto u = static_cast<float>(sw[k] * (p.x - cx));
      const auto v = static_cast<float>(sw[k] * (p.z - cz));
      const auto t = static_cast<float>(sw[k] * (p.y - cy));
      uvt[k] = u;
      uvt[K + k] = v;
      uvt[2 * K + k] = t;
      a += static_cast<double>(u) * u + static_cast<double>(v) * v + static_cast<double>(t) * t;
    }
    fr.a[f] = a;
  }
  // Horizontal centroids relative to the corpus mean: smaller numbers for the
  // per-pair double sums, the same distances.
  double mean_x = 0.0, mean_z = 0.0;
  for (std::size_t f = 0; f < N; ++f) {
    mean_x += fr.cx[f];
    mean_z += fr.cz[f];
  }
  mean_x /= static_cast<double>(N);
  mean_z /= static_cast<double>(N);
  for (std::size_t f = 0; f < N; ++f) {
    fr.cx[f] -= mean_x;
    fr.cz[f] -= mean_z;
  }
  fr.mx.assign(N, 0.0);
  fr.mz.assign(N, 0.0);
  fr.self.assign(N, 0.0);
  const auto L = static_cast<std::size_t>(pf.window_);
  for (int c = 0; c < pf.clip_count(); ++c) {
    for (auto s = static_cast<std::size_t>(pf.clip_first(c));
         s + L <= static_cast<std::size_t>(pf.clip_first(c + 1)); ++s) {
      double mx = 0.0, mz = 0.0, alpha = 0.0;
      for (std::size_t k = 0; k < L; ++k) {
        mx += fr.cx[s + k];
        mz += fr.cz[s + k];
        alpha += fr.a[s + k];
      }
      mx /= static_cast<double>(L);
      mz /= static_cast<double>(L);
      double spread = 0.0;
      for (std::size_t k = 0; k < L; ++k) {
        const double dx = fr.cx[s + k] - mx, dz = fr.cz[s + k] - mz;
        spread += dx * dx + dz * dz;
      }
      fr.mx[s] = mx;
      fr.mz[s] = mz;
      fr.self[s] = alpha + fr.weight_sum * spread;
    }
  }
  // Centroid heights relative to the corpus mean, as one more float feature
  // (h = √W_j (cy − mean)): Σ w (cy − cy')² = h² + h'² − 2 h h', so the GEMM
  // takes the cross term and self_e the squares, and the engine needs no
  // per-pair double work for heights.
  double mean_y = 0.0;
  for (std::size_t f = 0; f < N; ++f) mean_y += fr.cy[f];
  mean_y /= static_cast<double>(N);
  fr.h.resize(N);
  const double sqrt_wj = std::sqrt(fr.weight_sum);
  for (std::size_t f = 0; f < N; ++f) fr.h[f] = static_cast<float>(sqrt_wj * (fr.cy[f] - mean_y));
  fr.self_e.assign(N, 0.0);
  for (int c = 0; c < pf.clip_count(); ++c)
    for (auto s = static_cast<std::size_t>(pf.clip_first(c));
         s + L <= static_cast<std::size_t>(pf.clip_first(c + 1)); ++s) {
      double hh = 0.0;
      for (std::size_t k = 0; k < L; ++k) hh += static_cast<double>(fr.h[s + k]) * fr.h[s + k];
      fr.self_e[s] = fr.self[s] + hh;
    }
  if (options.contacts) {
    // The legs from every joint's mean height over the corpus, then each
    // clip labelled on its own positions (the same labels compile() stores,
    // offline/foot_contacts.h).
    std::vector<double> mean_height(J, 0.0);
    for (std::size_t f = 0; f < N; ++f)
      for (std::size_t j = 0; j < J; ++j) mean_height[j] += pf.positions_[f * J + j].y;
    for (double& h : mean_height) h /= static_cast<double>(N);
    const std::vector<rt::Leg> legs = find_legs(m0.skeleton, mean_height, pf.height_);
    pf.contact_legs_ = static_cast<int>(legs.size());
    pf.contacts_.assign(N * legs.size(), 0);
    for (int c = 0; c < pf.clip_count(); ++c) {
      const auto first = static_cast<std::size_t>(pf.clip_first(c));
      const auto n = static_cast<std::size_t>(pf.clip_first(c + 1)) - first;
      const std::span<const Vec3> positions(pf.positions_.data() + first * J, n * J);
      for (std::size_t l = 0; l < legs.size(); ++l) {
        const std::vector<std::uint8_t> label =
            label_contacts(*clips[static_cast<std::size_t>(c)], positions, legs[l], pf.height_);
        for (std::size_t f = 0; f < n && f < label.size(); ++f)
          pf.contacts_[(first + f) * legs.size() + l] = label[f];
      }
    }
  }
  return pf;
}

}  // namespace fg
