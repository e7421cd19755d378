#include "fatgraph/offline/synthesize.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "fatgraph/core/frame_count.h"
#include "fatgraph/offline/random.h"
#include "fatgraph/offline/script_lines.h"

namespace fg {

namespace {

bool parse_double(std::string_view t, double& v) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc{} && p == t.data() + t.size() && std::isfinite(v);
}

Error no_such_edge(const rt::Asset& asset, const ScriptEvent& e, const std::string& script_file) {
  return Error{script_file, e.line,
               "no fat edge named '" + e.action.substr(0, 60) + "' (give a name or an index 0.." +
                   std::to_string(asset.fat_edges().size() - 1) + ")"};
}

}  // namespace

std::vector<float> random_convex_weights(int members, std::uint64_t& state) {
  std::vector<float> w(static_cast<std::size_t>(members), 0.0f);
  const int k =
      1 + static_cast<int>(next_random(state) % static_cast<std::uint64_t>(std::min(4, members)));
  double sum = 0.0;
  for (int i = 0; i < k; ++i) {
    const auto m =
        static_cast<std::size_t>(next_random(state) % static_cast<std::uint64_t>(members));
    const double e =
        -std::log(1.0 - uniform(state));  // exponential: a uniform point of the simplex
    w[m] += static_cast<float>(e);
    sum += e;
  }
  if (!(sum > 0.0)) w[0] = 1.0f;
  return w;
}

Result<std::vector<ScriptEvent>> parse_script(std::string_view text, const std::string& file) {
  std::vector<ScriptEvent> events;
  for (const ScriptLine& script_line : script_lines(text)) {
    const int line_no = script_line.line;
    const std::vector<std::string>& words = script_line.words;
    auto fail = [&](std::string m) -> Result<std::vector<ScriptEvent>> {
      return Error{file, line_no, std::move(m)};
    };
    if (words.size() < 3 || words[0] != "at")
      return fail("expected 'at SECONDS action|default|weights|random-weights|control|target ...'");
    ScriptEvent e;
    e.line = line_no;
    if (!parse_double(words[1], e.time) || e.time < 0.0 || e.time > 86400.0)
      return fail("expected a time in seconds (0 to 86400) after 'at', got '" +
                  words[1].substr(0, 40) + "'");
    if (words[2] == "action" || words[2] == "default") {
      if (words.size() != 4) return fail("expected 'at T " + words[2] + " NAME|INDEX'");
      e.kind = words[2] == "action" ? ScriptEvent::Kind::kAction : ScriptEvent::Kind::kDefault;
      e.action = words[3];
    } else if (words[2] == "weights") {
      if (words.size() < 4)
        return fail("expected 'at T weights W0 W1 ...' (one weight per member)");
      e.kind = ScriptEvent::Kind::kWeights;
      for (std::size_t i = 3; i < words.size(); ++i) {
        double w = 0.0;
        if (!parse_double(words[i], w) || w < 0.0 || w > 1e6)
          return fail("expected a weight between 0 and 1e6, got '" + words[i].substr(0, 40) + "'");
        e.weights.push_back(static_cast<float>(w));
      }
    } else if (words[2] == "random-weights") {
      if (words.size() != 3) return fail("'random-weights' takes nothing after it");
      e.kind = ScriptEvent::Kind::kRandomWeights;
    } else if (words[2] == "control" || words[2] == "target") {
      const bool control = words[2] == "control";
      const std::size_t n = control ? 2 : 3;
      if (words.size() != 3 + n)
        return fail(control ? "expected 'at T control U V' (each in -1..1)"
                            : "expected 'at T target X Y Z' (world metres)");
      e.kind = control ? ScriptEvent::Kind::kControl : ScriptEvent::Kind::kTarget;
      for (std::size_t i = 3; i < words.size(); ++i) {
        double v = 0.0;
        const double limit = control ? 1.0 : 1e6;
        if (!parse_double(words[i], v) || v < -limit || v > limit)
          return fail(std::string("expected a number between ") +
                      (control ? "-1 and 1" : "-1e6 and 1e6") + ", got '" + words[i].substr(0, 40) +
                      "'");
        e.weights.push_back(static_cast<float>(v));
      }
    } else {
      return fail("unknown event '" + words[2].substr(0, 40) +
                  "' (expected action, default, weights, random-weights, control or target)");
    }
    events.push_back(std::move(e));
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const ScriptEvent& a, const ScriptEvent& b) { return a.time < b.time; });
  return events;
}

Result<Synthesis> synthesize(const rt::Asset& asset, const std::vector<ScriptEvent>& script,
                             const SynthesisOptions& options, const std::string& script_file) {
  if (!(options.seconds > 0.0 && options.seconds <= 86400.0))
    return Error{"", 0, "the length must be between 0 and 86400 seconds",
                 ErrorCode::kInvalidArgument, "seconds"};
  // Every action name before any work: a typo late in the script (or past
  // its end) is as wrong as one at its start.
  for (const ScriptEvent& e : script)
    if ((e.kind == ScriptEvent::Kind::kAction || e.kind == ScriptEvent::Kind::kDefault) &&
        asset.find_fat_edge(e.action) < 0)
      return no_such_edge(asset, e, script_file);
  auto created = rt::Character::create(asset, options.character);
  if (!created) return created.error();
  rt::Character& ch = *created;
  std::uint64_t rng = options.seed;
  const bool random_at_hubs = options.random_weights_at_hubs && script.empty();
  // Fresh mixes for whichever edge starts next (the current one included:
  // a self-loop starts again at its hub).
  auto randomize_next = [&] {
    for (int k = 0; k < static_cast<int>(asset.fat_edges().size()); ++k) {
      const auto w =
          random_convex_weights(asset.fat_edges()[static_cast<std::size_t>(k)].member_count, rng);
      (void)ch.set_weights_at_next_start(k, w);  // valid by construction
    }
  };
  if (random_at_hubs) {
    // The first edge too: set its weights before its first frame is kept.
    for (int k = 0; k < static_cast<int>(asset.fat_edges().size()); ++k)
      (void)ch.set_weights(
          k,
          random_convex_weights(asset.fat_edges()[static_cast<std::size_t>(k)].member_count, rng));
    ch.update(0.0f);
  }

  const int joints = asset.joint_count();
  const double dt = 1.0 / asset.fps();
  // Bounded: 86400 s at the asset limit of 1000 fps.
  const int frames = static_cast<int>(frame_count_for(options.seconds, asset.fps()));
  Synthesis out;
  out.motion.skeleton = asset.skeleton();
  out.motion.frame_time = dt;
  out.motion.resize(frames);
  out.motion.source = "synthesized";
  out.headings.assign(static_cast<std::size_t>(frames), 0.0f);
  std::size_t next_event = 0;
  std::uint64_t seen = 0;
  std::vector<Vec3> targets;  // arrived, not yet handed to the character
  std::size_t next_target = 0;
  for (int f = 0; f < frames; ++f) {
    const double now = f * dt;
    if (f > 0) ch.update(static_cast<float>(dt));
    while (next_event < script.size() && script[next_event].time <= now + 1e-9) {
      const ScriptEvent& e = script[next_event++];
      switch (e.kind) {
        case ScriptEvent::Kind::kAction:
        case ScriptEvent::Kind::kDefault: {
          const int k = asset.find_fat_edge(e.action);
          if (k < 0) return no_such_edge(asset, e, script_file);  // checked above
          if (e.kind == ScriptEvent::Kind::kAction)
            (void)ch.queue_action(k);
          else
            (void)ch.set_default_action(asset.fat_edges()[static_cast<std::size_t>(k)].from_hub,
                                        k);  // the edge leaves that hub
          break;
        }
        case ScriptEvent::Kind::kWeights:
          if (Status s = ch.set_weights(ch.fat_edge(), e.weights); !s)
            return Error{script_file, e.line,
                         s.error().message + " (fat edge '" +
                             asset.fat_edges()[static_cast<std::size_t>(ch.fat_edge())].name +
                             "' plays at this time)"};
          break;
        case ScriptEvent::Kind::kControl:
          (void)ch.set_control(e.weights[0], e.weights[1]);  // finite by the parser
          break;
        case ScriptEvent::Kind::kTarget:
          targets.push_back({e.weights[0], e.weights[1], e.weights[2]});
          break;
        case ScriptEvent::Kind::kRandomWeights:
          (void)ch.set_weights(
              ch.fat_edge(),
              random_convex_weights(
                  asset.fat_edges()[static_cast<std::size_t>(ch.fat_edge())].member_count, rng));
          break;
      }
      if (f > 0 || (e.kind != ScriptEvent::Kind::kAction && e.kind != ScriptEvent::Kind::kDefault))
        ch.update(0.0f);  // the frame shows the change
    }
    // One target per edge, in order: the first edge takes one given at its
    // very start, later ones wait for the edge after the one playing.
    if (next_target < targets.size() && !ch.has_pending_target()) {
      const bool at_start = f == 0 && rt::find_parameter_space(asset, ch.fat_edge()) != nullptr;
      const Vec3 target = targets[next_target++];
      if (options.look_ahead && next_target < targets.size())
        (void)ch.set_target(target, targets[next_target], at_start);  // finite by the parser
      else
        (void)ch.set_target(target, at_start);
      if (at_start) ch.update(0.0f);
    }
    if (ch.edges_started() != seen) {
      seen = ch.edges_started();
      PlayedEdge played{ch.edge_start_time(), ch.fat_edge(), ch.active_members()};
      played.shortest_member_s = 1e300;
      for (const std::int32_t m : ch.active_member_indices()) {
        const rt::Segment& seg = asset.segments()[static_cast<std::size_t>(
            asset.members()[static_cast<std::size_t>(m)].segment)];
        const double d = (seg.frame_count - 1) / asset.fps();
        played.shortest_member_s = std::min(played.shortest_member_s, d);
        played.longest_member_s = std::max(played.longest_member_s, d);
      }
      if (played.longest_member_s == 0.0) played.shortest_member_s = 0.0;
      if (const rt::ParameterSpace* space = rt::find_parameter_space(asset, ch.fat_edge())) {
        played.joint = space->joint;
        played.time = space->time;
        const rt::TargetReport& t = ch.target_report();
        if (t.resolved && t.edge_serial == seen) {
          played.has_target = played.has_expected = true;
          played.target = t.target;
          played.expected = t.expected;
        }
      }
      out.edges.push_back(played);
      if (random_at_hubs) randomize_next();
    }
    out.headings[static_cast<std::size_t>(f)] = ch.heading();
    auto rot = out.motion.frame_rotations(f);
    auto tr = out.motion.frame_translations(f);
    Vec3 root{};
    ch.pose(rot, root);
    for (int j = 0; j < joints; ++j)
      tr[static_cast<std::size_t>(j)] = asset.skeleton().offsets[static_cast<std::size_t>(j)];
    tr[0] = root;
    bool bad = !is_finite(root);
    for (const Quat& q : rot) bad = bad || !std::isfinite(q.w + q.x + q.y + q.z);
    if (bad) ++out.nan_frames;
  }
  return out;
}

}  // namespace fg
