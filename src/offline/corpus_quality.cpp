#include "fatgraph/offline/corpus_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cairo_picture.h"
#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/motion_quality.h"
#include "fatgraph/offline/synthesize.h"
#include "fatgraph/runtime/parameter_space.h"

namespace fg {

namespace {

// Horizontal root speed per frame (m/s), each frame's from the step to the
// next frame (the last repeats the one before), averaged over `window`
// frames centred on it.
std::vector<double> smoothed_root_speed(const Motion& m, int window) {
  const int n = m.frame_count;
  std::vector<double> raw(static_cast<std::size_t>(std::max(0, n)), 0.0);
  for (int f = 0; f + 1 < n; ++f) {
    const Vec3 d = m.root_translation(f + 1) - m.root_translation(f);
    raw[static_cast<std::size_t>(f)] = std::hypot(d.x, d.z) * m.fps();
  }
  if (n >= 2) raw.back() = raw[raw.size() - 2];
  std::vector<double> prefix(raw.size() + 1, 0.0);
  for (std::size_t i = 0; i < raw.size(); ++i) prefix[i + 1] = prefix[i] + raw[i];
  std::vector<double> out(raw.size());
  const int half = window / 2;
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - half), b = std::min(n, f + half + 1);
    out[static_cast<std::size_t>(f)] =
        (prefix[static_cast<std::size_t>(b)] - prefix[static_cast<std::size_t>(a)]) / (b - a);
  }
  return out;
}

// Rotation steps (rad per frame, the largest over joints) of every frame.
void append_rotation_steps(const Motion& m, std::vector<double>& steps) {
  const AngularProfile p = angular_profile(m);
  for (std::size_t f = 0; f + 1 < p.speed.size(); ++f) steps.push_back(p.speed[f] / m.fps());
}

TakeRanges measure_takes(const rt::Asset& asset, const std::vector<Motion>& takes) {
  TakeRanges r;
  r.takes = static_cast<int>(takes.size());
  r.height = asset.height();
  std::vector<double> steps, accelerations, speeds, knee_steps;
  double speed_frames = 0.0, skate_weight = 0.0;
  for (const Motion& m : takes) {
    const std::vector<double> k = knee_angle_steps(m);
    knee_steps.insert(knee_steps.end(), k.begin(), k.end());
    r.seconds += m.duration();
    const MotionQuality q = measure_quality(m);
    const double frames = std::max(0, m.frame_count - 1);
    r.root_speed_mean += q.root_speed_mean * frames;
    speed_frames += frames;
    r.root_speed_fastest = std::max(r.root_speed_fastest, q.root_speed_mean);
    // The contact-weighted mean: each take's mean over its contact frames.
    const double contacts = q.contact_fraction * std::max(0, m.frame_count - 2);
    r.foot_skating += q.foot_skating * contacts;
    skate_weight += contacts;
    append_rotation_steps(m, steps);
    const AngularProfile p = angular_profile(m);
    accelerations.insert(accelerations.end(), p.acceleration.begin(), p.acceleration.end());
    const std::vector<double> s = smoothed_root_speed(m, static_cast<int>(m.fps() / 2));
    speeds.insert(speeds.end(), s.begin(), s.end());
  }
  if (speed_frames > 0.0) r.root_speed_mean /= speed_frames;
  if (skate_weight > 0.0) r.foot_skating /= skate_weight;
  r.rotation_step_p999 = quantile(steps, 0.999);
  r.knee_step_p999 = quantile(knee_steps, 0.999);
  r.knee_step_max = quantile(knee_steps, 1.0);
  r.rotation_step_max = quantile(steps, 1.0);
  r.angular_acceleration_p99 = quantile(accelerations, 0.99);
  r.speed_p05 = quantile(speeds, 0.05);
  r.speed_p95 = quantile(speeds, 0.95);
  return r;
}

// Whether the fat edge has a locomotion space (rt::is_locomotion_space).
bool has_locomotion_space(const rt::Asset& asset, int fat_edge) {
  const rt::ParameterSpace* s = rt::find_parameter_space(asset, fat_edge);
  return s && rt::is_locomotion_space(asset, *s);
}

// The largest fat edge whose parameter space is locomotion (the root at
// the edge's last reference frame), or -1.
int locomotion_edge(const rt::Asset& asset) {
  int best = -1;
  for (const rt::ParameterSpace& s : asset.parameter_spaces()) {
    const int e = s.fat_edge;
    if (!rt::is_locomotion_space(asset, s)) continue;
    if (best < 0 || asset.fat_edges()[static_cast<std::size_t>(e)].member_count >
                        asset.fat_edges()[static_cast<std::size_t>(best)].member_count)
      best = e;
  }
  return best;
}

// The median floor distance from a member's first root to its last.
double median_step(const rt::Asset& asset, int fat_edge) {
  std::vector<double> d;
  for (const rt::Member& m : asset.edge_members(fat_edge)) {
    const rt::Segment& s = asset.segments()[static_cast<std::size_t>(m.segment)];
    const rt::RootSample& a = asset.roots()[static_cast<std::size_t>(s.first_frame)];
    const rt::RootSample& b =
        asset.roots()[static_cast<std::size_t>(s.first_frame + s.frame_count - 1)];
    d.push_back(std::hypot(b.x - a.x, b.z - a.z));
  }
  return quantile(d, 0.5);
}

// The root's floor position at `seconds` in `m`, linear between frames.
Vec3 root_at_time(const Motion& m, double seconds) {
  const double f = std::clamp(seconds * m.fps(), 0.0, static_cast<double>(m.frame_count - 1));
  const int a = std::min(static_cast<int>(f), m.frame_count - 1);
  const int b = std::min(a + 1, m.frame_count - 1);
  const auto u = static_cast<float>(f - a);
  const Vec3 p = m.root_translation(a), q = m.root_translation(b);
  return {p.x + u * (q.x - p.x), 0.0f, p.z + u * (q.z - p.z)};
}

// `side` +1 turns left (+X is the character's left), -1 right.
Result<TargetFollowing> follow_circle(const rt::Asset& asset, const CorpusQualityOptions& o,
                                      const std::string& scratch_dir, double side) {
  TargetFollowing t;
  const int edge = locomotion_edge(asset);
  if (edge < 0) {
    t.why_not = "no locomotion parameter space (the root at an edge's end)";
    return t;
  }
  t.step_m = median_step(asset, edge);
  if (!(t.step_m > 0.01)) {
    t.why_not = "the locomotion edge's median step is under 1 cm";
    return t;
  }
  // Targets along a circle through the start point, tangent to the start
  // heading (+Z) and turning to `side`, one step of arc apart.
  const double r = o.circle_radius;
  t.turn_needed_deg = t.step_m / r * 180.0 / 3.14159265358979;
  t.turn_most_deg = -1e9;
  for (const rt::Member& m : asset.edge_members(edge)) {
    const rt::Segment& s = asset.segments()[static_cast<std::size_t>(m.segment)];
    const double turn =
        asset.roots()[static_cast<std::size_t>(s.first_frame + s.frame_count - 1)].heading;
    t.turn_most_deg = std::max(t.turn_most_deg, side * turn * 180.0 / 3.14159265358979);
  }
  const rt::Segment& ref = asset.reference_segment(edge);
  const double step_s = (ref.frame_count - 1) / asset.fps();
  const int count = static_cast<int>(std::ceil(o.seconds / step_s)) + 2;
  std::vector<ScriptEvent> script;
  for (int k = 1; k <= count; ++k) {
    const double a = k * t.step_m / r;
    ScriptEvent e;
    e.kind = ScriptEvent::Kind::kTarget;
    e.time = 0.0;
    e.weights = {static_cast<float>(side * (r - r * std::cos(a))), 0.0f,
                 static_cast<float>(r * std::sin(a))};
    script.push_back(std::move(e));
  }
  // The locomotion edge plays throughout: it is its hub's default.
  ScriptEvent walk;
  walk.kind = ScriptEvent::Kind::kDefault;
  walk.action = std::to_string(edge);
  script.insert(script.begin(), walk);
  SynthesisOptions so;
  so.seconds = o.seconds;
  so.seed = o.first_seed;
  so.character = o.character;
  so.character.start_edge = edge;
  so.character.start_hub = asset.fat_edges()[static_cast<std::size_t>(edge)].from_hub;
  auto played = synthesize(asset, script, so, "circle of targets");
  if (!played) return played.error();
  // Measured on the file, not on the run time's state.
  const std::string path = (std::filesystem::path(scratch_dir) / "circle.bvh").string();
  if (Status s = save_bvh(path, played->motion); !s) return s.error();
  auto reread = read_bvh(path);
  std::error_code ec;
  std::filesystem::remove(path, ec);
  if (!reread) return reread.error();
  const Motion& m = *reread;
  std::vector<double> to_target, to_prediction;
  const double h = asset.height();
  for (std::size_t k = 0; k + 1 < played->edges.size(); ++k) {
    const PlayedEdge& e = played->edges[k];
    // Every aimed step on a locomotion space: with mirrored hubs a step
    // and its mirror image alternate.
    if (!e.has_target || !e.has_expected || !has_locomotion_space(asset, e.fat_edge)) continue;
    const Vec3 end = root_at_time(m, played->edges[k + 1].start);
    to_target.push_back(std::hypot(end.x - e.target.x, end.z - e.target.z) / h);
    to_prediction.push_back(std::hypot(end.x - e.expected.x, end.z - e.expected.z) / h);
  }
  if (to_target.empty()) {
    t.why_not = "no edge was aimed";
    return t;
  }
  t.measured = true;
  t.targets = static_cast<int>(to_target.size());
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  t.target_mean = mean(to_target);
  t.target_p95 = quantile(to_target, 0.95);
  t.prediction_mean = mean(to_prediction);
  t.prediction_p95 = quantile(to_prediction, 0.95);
  return t;
}

}  // namespace

Result<CorpusQuality> measure_corpus_quality(const rt::Asset& asset,
                                             const std::vector<Motion>& takes,
                                             const CorpusQualityOptions& o,
                                             const std::string& scratch_dir,
                                             const std::function<void(double)>& progress) {
  if (takes.empty())
    return Error{"", 0, "no takes to measure against", ErrorCode::kInvalidArgument};
  if (!(o.seconds > 0.0 && o.seconds <= 86400.0))
    return Error{"", 0, "the length must be between 0 and 86400 seconds",
                 ErrorCode::kInvalidArgument, "seconds"};
  if (o.seeds < 1 || o.seeds > 1000)
    return Error{"", 0, "seeds must be between 1 and 1000", ErrorCode::kInvalidArgument, "seeds"};
  if (!(o.circle_radius > 0.0 && o.circle_radius < 1e4))
    return Error{"", 0, "the circle's radius must be between 0 and 1e4 metres",
                 ErrorCode::kInvalidArgument, "circle_radius"};
  for (const Motion& m : takes)
    if (std::fabs(m.fps() - asset.fps()) > 1e-6 * asset.fps())
      return Error{"", 0,
                   "take '" + m.source + "' is at " + std::to_string(m.fps()) +
                       " fps, the asset at " + std::to_string(asset.fps())};
  auto tick = [&](double x) {
    if (progress) progress(x);
  };
  CorpusQuality q;
  for (int e = 0; e < static_cast<int>(asset.fat_edges().size()); ++e) {
    FatEdgeShape s;
    s.shortest_s = 1e300;
    for (const rt::Member& m : asset.edge_members(e)) {
      const double d =
          (asset.segments()[static_cast<std::size_t>(m.segment)].frame_count - 1) / asset.fps();
      s.shortest_s = std::min(s.shortest_s, d);
      s.longest_s = std::max(s.longest_s, d);
      ++s.members;
    }
    q.fat_edges.push_back(s);
  }
  q.takes = measure_takes(asset, takes);
  tick(0.1);

  SynthesisRanges& r = q.synthesis;
  r.fps = asset.fps();
  r.shortest_ratio = 1e300;
  double speed_frames = 0.0, skate_weight = 0.0;
  for (int k = 0; k < o.seeds; ++k) {
    SynthesisOptions so;
    so.seconds = o.seconds;
    so.seed = o.first_seed + static_cast<std::uint64_t>(k);
    so.character = o.character;
    auto s = synthesize(asset, {}, so);
    if (!s) return s.error();
    const Motion& m = s->motion;
    r.seconds += m.duration();
    for (std::size_t i = 0; i + 1 < s->edges.size(); ++i) {
      const PlayedEdge& e = s->edges[i];
      const double d = s->edges[i + 1].start - e.start;
      ++r.segments;
      if (d >= 0.9 * e.shortest_member_s && d <= 1.1 * e.longest_member_s) ++r.within_bounds;
      if (e.shortest_member_s > 0.0)
        r.shortest_ratio = std::min(r.shortest_ratio, d / e.shortest_member_s);
      if (e.longest_member_s > 0.0)
        r.longest_ratio = std::max(r.longest_ratio, d / e.longest_member_s);
    }
    const MotionQuality mq = measure_quality(m);
    const double frames = std::max(0, m.frame_count - 1);
    r.root_speed_mean += mq.root_speed_mean * frames;
    speed_frames += frames;
    const double contacts = mq.contact_fraction * std::max(0, m.frame_count - 2);
    r.foot_skating += mq.foot_skating * contacts;
    skate_weight += contacts;
    const AngularProfile p = angular_profile(m);
    for (std::size_t f = 0; f + 1 < p.speed.size(); ++f)
      r.rotation_step_max = std::max(r.rotation_step_max, p.speed[f] / m.fps());
    std::vector<int> hub_frames;
    for (std::size_t i = 1; i < s->edges.size(); ++i)
      hub_frames.push_back(static_cast<int>(std::lround(s->edges[i].start * m.fps())));
    r.hub_angular_acceleration =
        std::max(r.hub_angular_acceleration, largest_near(p, hub_frames, 2).max_acceleration);
    for (double step : knee_angle_steps(m)) r.knee_step_max = std::max(r.knee_step_max, step);
    if (k == 0) {
      r.speed_curve = smoothed_root_speed(m, static_cast<int>(m.fps() / 2));
      // The same seed with foot locking the other way.
      so.character.foot_locking = !o.character.foot_locking;
      auto other = synthesize(asset, {}, so);
      if (!other) return other.error();
      r.foot_skating_other = measure_quality(other->motion).foot_skating;
      for (double step : knee_angle_steps(other->motion))
        r.knee_step_max_other = std::max(r.knee_step_max_other, step);
    }
    tick(0.1 + 0.7 * (k + 1) / o.seeds);
  }
  if (speed_frames > 0.0) r.root_speed_mean /= speed_frames;
  if (skate_weight > 0.0) r.foot_skating /= skate_weight;
  if (r.segments == 0) r.shortest_ratio = 0.0;

  auto t = follow_circle(asset, o, scratch_dir, 1.0);
  if (!t) return t.error();
  q.targets = *t;
  auto right = follow_circle(asset, o, scratch_dir, -1.0);
  if (!right) return right.error();
  q.targets_right = *right;
  tick(1.0);
  return q;
}

Status write_root_speed_picture(const std::string& path, const CorpusQuality& q,
                                const std::string& title) {
  const int width = 1000, height = 360;
  const std::vector<double>& curve = q.synthesis.speed_curve;
  double top = std::max({q.takes.speed_p95, q.takes.root_speed_fastest, 0.5});
  for (double v : curve) top = std::max(top, v);
  top *= 1.1;
  const double left = 60.0, right = 20.0, upper = 40.0, lower = 40.0;
  const double plot_w = width - left - right, plot_h = height - upper - lower;
  const double seconds = curve.empty() ? 1.0 : static_cast<double>(curve.size()) / q.synthesis.fps;
  auto x_of = [&](double s) { return left + plot_w * s / seconds; };
  auto y_of = [&](double v) { return upper + plot_h * (1.0 - v / top); };
  return picture::write_by_extension(path, width, height, [&](cairo_t* cr) {
    // The takes' band and lines.
    cairo_set_source_rgb(cr, 0.85, 0.88, 0.92);
    cairo_rectangle(cr, left, y_of(q.takes.speed_p95), plot_w,
                    y_of(q.takes.speed_p05) - y_of(q.takes.speed_p95));
    cairo_fill(cr);
    const double dash[] = {6.0, 4.0};
    cairo_set_line_width(cr, 1.5);
    cairo_set_dash(cr, dash, 2, 0.0);
    cairo_set_source_rgb(cr, 0.2, 0.4, 0.2);
    cairo_move_to(cr, left, y_of(q.takes.root_speed_mean));
    cairo_line_to(cr, left + plot_w, y_of(q.takes.root_speed_mean));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.7, 0.2, 0.2);
    cairo_move_to(cr, left, y_of(q.takes.root_speed_fastest));
    cairo_line_to(cr, left + plot_w, y_of(q.takes.root_speed_fastest));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    // The synthesized speed.
    cairo_set_source_rgb(cr, 0.1, 0.3, 0.8);
    cairo_set_line_width(cr, 1.2);
    for (std::size_t f = 0; f < curve.size(); ++f) {
      const double x = x_of(static_cast<double>(f) / q.synthesis.fps), y = y_of(curve[f]);
      if (f == 0)
        cairo_move_to(cr, x, y);
      else
        cairo_line_to(cr, x, y);
    }
    cairo_stroke(cr);
    // Axes, ticks and captions.
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, left, upper, plot_w, plot_h);
    cairo_stroke(cr);
    picture::use_font(cr, 11.0);
    const double vstep = picture::round_step(top / 6.0);
    for (double v = 0.0; v <= top; v += vstep) {
      char label[32];
      std::snprintf(label, sizeof label, "%.2f", v);
      picture::text_at(cr, 8.0, y_of(v) + 4.0, label);
    }
    const double sstep = picture::round_step(seconds / 10.0);
    for (double s = 0.0; s <= seconds; s += sstep) {
      char label[32];
      std::snprintf(label, sizeof label, "%g s", s);
      picture::text_at(cr, x_of(s) - 8.0, height - lower + 16.0, label);
    }
    picture::use_font(cr, 13.0, true);
    picture::text_at(cr, left, 22.0, picture::fit_text(cr, title, plot_w * 0.55));
    picture::use_font(cr, 11.0);
    std::ostringstream legend;
    legend.precision(3);
    legend << "root speed (m/s), 0.5 s mean: synthesized (blue), takes' 5-95% (band), mean "
           << q.takes.root_speed_mean << " (green), fastest take " << q.takes.root_speed_fastest
           << " (red)";
    picture::text_at(cr, left, height - 6.0, legend.str());
  });
}

}  // namespace fg
