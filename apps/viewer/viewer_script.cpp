#include "viewer_script.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "fatgraph/offline/script_lines.h"

namespace fg::viewer {

namespace {

bool number(const std::string& t, double& v) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc{} && p == t.data() + t.size() && std::isfinite(v);
}

bool known_key(const std::string& k) {
  static const char* keys[] = {"1", "2", "3", "4", "5", "6",  "7",    "8",    "9",
                               "W", "A", "S", "D", "C", "UP", "DOWN", "LEFT", "RIGHT"};
  return std::any_of(std::begin(keys), std::end(keys), [&](const char* x) { return k == x; });
}

}  // namespace

std::optional<ViewerMode> parse_viewer_mode(std::string_view name) {
  if (name == "play") return ViewerMode::kPlay;
  if (name == "author") return ViewerMode::kAuthor;
  if (name == "parameterize") return ViewerMode::kParameterize;
  return std::nullopt;
}

Result<std::vector<ViewerEvent>> parse_viewer_script(std::string_view text,
                                                     const std::string& file) {
  std::vector<ViewerEvent> events;
  for (const ScriptLine& script_line : script_lines(text)) {
    const int line_no = script_line.line;
    const std::vector<std::string>& w = script_line.words;
    auto fail = [&](const std::string& m) -> Result<std::vector<ViewerEvent>> {
      return Error{file, line_no, m};
    };
    if (w.size() < 3 || w[0] != "at") return fail("expected 'at T EVENT ...'");
    ViewerEvent e;
    e.line = line_no;
    if (!number(w[1], e.time) || e.time < 0.0 || e.time > 86400.0)
      return fail("expected a time in seconds (0 to 86400) after 'at', got '" + w[1].substr(0, 40) +
                  "'");
    auto numbers = [&](std::size_t n, double lo, double hi, float* out) -> std::string {
      if (w.size() != 3 + n)
        return "'" + w[2] + "' takes " + std::to_string(n) + " number" + (n > 1 ? "s" : "");
      for (std::size_t i = 0; i < n; ++i) {
        double v = 0.0;
        if (!number(w[3 + i], v) || v < lo || v > hi)
          return "expected a number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                 ", got '" + w[3 + i].substr(0, 40) + "'";
        out[i] = static_cast<float>(v);
      }
      return {};
    };
    float v[3] = {0, 0, 0};
    std::string m;
    const std::string& k = w[2];
    if (k == "key") {
      if (w.size() != 4 || !known_key(w[3]))
        return fail("expected 'at T key K' with K one of 1-9 W A S D C UP DOWN LEFT RIGHT");
      e.kind = ViewerEvent::Kind::kKey;
      e.text = w[3];
    } else if (k == "stick" || k == "control") {
      m = numbers(2, -1.0, 1.0, v);
      e.kind = k == "stick" ? ViewerEvent::Kind::kStick : ViewerEvent::Kind::kControl;
    } else if (k == "click") {
      m = numbers(2, 0.0, 100000.0, v);
      e.kind = ViewerEvent::Kind::kClick;
    } else if (k == "target") {
      m = numbers(3, -1e6, 1e6, v);
      e.kind = ViewerEvent::Kind::kTarget;
    } else if (k == "crowd") {
      m = numbers(1, 0.0, 20000.0, v);
      e.kind = ViewerEvent::Kind::kCrowd;
    } else if (k == "screenshot" || k == "action") {
      if (w.size() != 4)
        return fail("expected 'at T " + k + " " + (k == "action" ? "NAME" : "FILE") + "'");
      e.kind = k == "action" ? ViewerEvent::Kind::kAction : ViewerEvent::Kind::kScreenshot;
      e.text = w[3];
    } else if (k == "mode") {
      const auto mode = w.size() == 4 ? parse_viewer_mode(w[3]) : std::nullopt;
      if (!mode) return fail("expected 'at T mode play|author|parameterize'");
      e.kind = ViewerEvent::Kind::kMode;
      e.mode = *mode;
      e.text = w[3];
    } else if (k == "param-edge") {
      m = numbers(1, 0.0, 1e6, v);
      e.kind = ViewerEvent::Kind::kParamEdge;
    } else if (k == "param-time") {
      m = numbers(1, -1.0, 1e7, v);
      e.kind = ViewerEvent::Kind::kParamTime;
    } else if (k == "param-pick") {
      m = numbers(2, -1.0, 1.0, v);
      e.kind = ViewerEvent::Kind::kParamPick;
    } else if (k == "param-joint") {
      if (w.size() != 4) return fail("expected 'at T param-joint NAME' (or auto)");
      e.kind = ViewerEvent::Kind::kParamJoint;
      e.text = w[3];
    } else if (k == "param-weights") {
      if (w.size() < 4) return fail("expected 'at T param-weights W0 W1 ...'");
      for (std::size_t i = 3; i < w.size(); ++i) {
        double x = 0.0;
        if (!number(w[i], x) || x < -1.0 || x > 1e6)
          return fail("expected a weight (-1 or more), got '" + w[i].substr(0, 40) + "'");
        e.values.push_back(static_cast<float>(x));
      }
      e.kind = ViewerEvent::Kind::kParamWeights;
    } else if (k == "pointer") {
      m = numbers(2, 0.0, 100000.0, v);
      e.kind = ViewerEvent::Kind::kPointer;
    } else if (k == "button") {
      if (w.size() != 5 || (w[3] != "left" && w[3] != "right") || (w[4] != "down" && w[4] != "up"))
        return fail("expected 'at T button left|right down|up'");
      e.kind = ViewerEvent::Kind::kButton;
      e.text = w[3];
      v[0] = w[4] == "down" ? 1.0f : 0.0f;
    } else if (k == "scrub") {
      m = numbers(2, 0.0, 1e9, v);
      if (m.empty() && (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1])))
        m = "expected 'at T scrub CLIP FRAME' with whole numbers";
      e.kind = ViewerEvent::Kind::kScrub;
    } else {
      return fail("unknown event '" + k.substr(0, 40) +
                  "' (expected key, stick, click, screenshot, crowd, action, control, "
                  "target, mode, scrub, pointer, button or param-edge, param-joint, "
                  "param-time, param-pick, param-weights)");
    }
    if (!m.empty()) return fail(m);
    e.a = v[0];
    e.b = v[1];
    e.c = v[2];
    events.push_back(std::move(e));
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const ViewerEvent& a, const ViewerEvent& b) { return a.time < b.time; });
  return events;
}

}  // namespace fg::viewer
