#include "fatgraph/io/bvh_reader.h"

#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

#include "text_scanner.h"

namespace fg {

namespace {

// Headers print 1/rate rounded ("0.0333333", ".0083333"). When a rate with
// at most three decimals gives back the printed digits, that rate is what
// the file means: taking it exactly keeps a clip at 30 or 120 fps from being
// resampled (and losing its last frame) when that rate is asked for.
double exact_frame_time(std::string_view token, double frame_time) {
  const auto dot = token.find('.');
  if (dot == std::string_view::npos || token.find_first_of("eE") != std::string_view::npos)
    return frame_time;
  const double half_unit = 0.5 * std::pow(10.0, -static_cast<double>(token.size() - dot - 1));
  for (const double step : {1.0, 100.0, 1000.0}) {
    const double rate = std::round(step / frame_time) / step;
    const double diff = std::fabs(1.0 / rate - frame_time);
    // The relative bound keeps a short token ("0.3") from snapping to a
    // nearby round rate it does not mean.
    if (rate > 0.0 && diff <= half_unit * (1.0 + 1e-9) && diff <= 5e-5 * frame_time)
      return 1.0 / rate;
  }
  return frame_time;
}

using detail::parse_int;
using detail::parse_number;
using detail::quote_token;
using detail::TextScanner;

// One channel of a joint: which joint, and what it drives.
enum class ChannelKind : std::uint8_t { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

struct JointChannels {
  int first = 0;  // index of its first value in a frame line
  std::vector<ChannelKind> kinds;
};

std::optional<ChannelKind> parse_channel(std::string_view t) {
  // Exporters differ in case ("Xrotation", "XROTATION", "xrotation").
  if (t.size() != 9) return std::nullopt;
  std::string lower(t);
  for (char& c : lower) c = static_cast<char>((c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c);
  if (lower == "xposition") return ChannelKind::kXpos;
  if (lower == "yposition") return ChannelKind::kYpos;
  if (lower == "zposition") return ChannelKind::kZpos;
  if (lower == "xrotation") return ChannelKind::kXrot;
  if (lower == "yrotation") return ChannelKind::kYrot;
  if (lower == "zrotation") return ChannelKind::kZrot;
  return std::nullopt;
}

// Larger values are not lengths or angles but corruption; they would also
// overflow the floats the motion is stored in.
constexpr double kMaxMagnitude = 1e9;

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& name, const BvhReadOptions& options)
      : scan_(text), name_(name), options_(options) {}

  Result<Motion> run() {
    if (auto e = parse_hierarchy(); !e) return e.error();
    if (auto e = parse_motion(); !e) return e.error();
    motion_.source = name_;
    return std::move(motion_);
  }

 private:
  Error error(const std::string& what) const { return Error{name_, scan_.line(), what}; }
  Error error_at(int line, const std::string& what) const { return Error{name_, line, what}; }

  // Expects the next token to be `word` (case-sensitive, as written by every
  // exporter we know).
  Status expect(std::string_view word) {
    const std::string_view t = scan_.next_token();
    if (t == word) return Ok{};
    if (t.empty()) return error("unexpected end of file: expected '" + std::string(word) + "'");
    return error("expected '" + std::string(word) + "', found " + quote_token(t));
  }

  Status read_vec3(Vec3& out) {
    double v[3];
    for (double& x : v) {
      const std::string_view t = scan_.next_token();
      if (t.empty()) return error("unexpected end of file: expected a number in OFFSET");
      if (!parse_number(t, x) || std::fabs(x) > kMaxMagnitude)
        return error("expected a finite number (|x| <= 1e9) in OFFSET, found " + quote_token(t));
    }
    out = {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
    return Ok{};
  }

  // Joint name: the rest of the line, trimmed (some exporters allow spaces).
  Status read_name(std::string& out) {
    scan_.skip_blanks_to_line_end();
    const int line = scan_.line();
    std::string_view rest = scan_.rest_of_line();
    while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t')) rest.remove_suffix(1);
    if (rest.empty()) return error_at(line, "expected a joint name after ROOT/JOINT");
    if (rest.size() > 256) return error_at(line, "joint name is longer than 256 characters");
    out.assign(rest);
    return Ok{};
  }

  Status parse_hierarchy() {
    const std::string_view first = scan_.next_token();
    if (first.empty()) return error("empty file: expected 'HIERARCHY'");
    if (first != "HIERARCHY")
      return error("not a BVH file: expected 'HIERARCHY', found " + quote_token(first));
    if (auto e = expect("ROOT"); !e) return e;

    // Iterative descent with an explicit stack: hostile nesting cannot
    // overflow the call stack.
    struct Open {
      int joint;  // -1 for an End Site block
      int line;
    };
    std::vector<Open> stack;
    Skeleton& sk = motion_.skeleton;
    int channel_total = 0;

    auto begin_joint = [&](int parent) -> Status {
      std::string name;
      const int name_line = scan_.line();
      if (auto e = read_name(name); !e) return e;
      if (sk.joint_count() >= kMaxBvhJoints)
        return error_at(name_line, "more than " + std::to_string(kMaxBvhJoints) + " joints");
      if (sk.find(name)) return error_at(name_line, "joint name '" + name + "' is used twice");
      const int line = scan_.line();
      if (auto e = expect("{"); !e) return e;
      Vec3 offset;
      if (auto e = expect("OFFSET"); !e) return e;
      if (auto e = read_vec3(offset); !e) return e;
      const int j = sk.add_joint(std::move(name), parent, offset);
      channels_.emplace_back();
      // CHANNELS is optional: a joint without it is fixed.
      if (scan_.peek_token() == "CHANNELS") {
        scan_.next_token();
        const std::string_view count_token = scan_.next_token();
        long long count = 0;
        if (!parse_int(count_token, count) || count < 0 || count > 6)
          return error("expected a channel count from 0 to 6, found " + quote_token(count_token));
        JointChannels& jc = channels_.back();
        jc.first = channel_total;
        bool seen[6] = {};
        std::string order;
        for (long long c = 0; c < count; ++c) {
          const std::string_view t = scan_.next_token();
          const auto kind = parse_channel(t);
          if (!kind)
            return error("expected a channel name (Xposition ... Zrotation), found " +
                         quote_token(t));
          if (seen[static_cast<int>(*kind)])
            return error("channel " + quote_token(t) + " listed twice");
          seen[static_cast<int>(*kind)] = true;
          jc.kinds.push_back(*kind);
          if (*kind >= ChannelKind::kXrot)
            order += static_cast<char>('X' + (static_cast<int>(*kind) - 3));
          else
            sk.has_position_channels[static_cast<std::size_t>(j)] = true;
        }
        // Complete a partial rotation list with the missing axes; their
        // angles are always zero, so the rotation is unchanged.
        for (char a : {'X', 'Y', 'Z'})
          if (order.find(a) == std::string::npos) order += a;
        sk.rotation_orders[static_cast<std::size_t>(j)] = *parse_rotation_order(order);
        channel_total += static_cast<int>(count);
      }
      stack.push_back({j, line});
      return Ok{};
    };

    if (auto e = begin_joint(-1); !e) return e;
    while (!stack.empty()) {
      const std::string_view t = scan_.next_token();
      if (t.empty())
        return error("unexpected end of file: " + std::to_string(stack.size()) +
                     " block(s) still open (the one opened on line " +
                     std::to_string(stack.back().line) + " first)");
      if (t == "}") {
        stack.pop_back();
      } else if (t == "JOINT") {
        if (stack.back().joint < 0) return error("a JOINT cannot be inside an End Site");
        if (auto e = begin_joint(stack.back().joint); !e) return e;
      } else if (t == "End") {
        if (stack.back().joint < 0) return error("an End Site cannot be inside an End Site");
        if (auto e = expect("Site"); !e) return e;
        const int line = scan_.line();
        if (auto e = expect("{"); !e) return e;
        if (auto e = expect("OFFSET"); !e) return e;
        Vec3 offset;
        if (auto e = read_vec3(offset); !e) return e;
        sk.end_sites.push_back({stack.back().joint, offset});
        stack.push_back({-1, line});
      } else if (t == "CHANNELS" || t == "OFFSET") {
        return error(quote_token(t) + " must come right after a joint's '{'");
      } else if (t == "ROOT") {
        return error("ROOT inside a joint: expected JOINT, End Site or '}'");
      } else if (t == "MOTION") {
        return error("MOTION before the hierarchy was closed: unbalanced braces");
      } else {
        return error("expected JOINT, End Site or '}', found " + quote_token(t));
      }
    }
    const std::string_view next = scan_.next_token();
    if (next == "ROOT")
      return error("a second ROOT: files with several skeletons are not supported");
    if (next == "}") return error("unbalanced braces: '}' after the root joint was closed");
    if (next.empty()) return error("unexpected end of file: expected 'MOTION'");
    if (next != "MOTION") return error("expected 'MOTION', found " + quote_token(next));
    channel_total_ = channel_total;
    return Ok{};
  }

  Status parse_motion() {
    if (auto e = expect("Frames:"); !e) return e;
    const std::string_view frames_token = scan_.next_token();
    long long frames = 0;
    if (!parse_int(frames_token, frames) || frames < 0)
      return error("expected a non-negative frame count after 'Frames:', found " +
                   quote_token(frames_token));
    if (frames > kMaxBvhFrames)
      return error("frame count " + std::to_string(frames) + " exceeds the limit of " +
                   std::to_string(kMaxBvhFrames));
    if (auto e = expect("Frame"); !e) return e;
    if (auto e = expect("Time:"); !e) return e;
    const std::string_view time_token = scan_.next_token();
    double frame_time = 0.0;
    if (!parse_number(time_token, frame_time) || frame_time < 0.0)
      return error("expected a frame time in seconds after 'Frame Time:', found " +
                   quote_token(time_token));
    if (frame_time == 0.0) {
      if (!(options_.fps_if_unknown > 0.0))
        return with_code(
            error("'Frame Time: 0' does not give the frame rate: give the file's own rate"),
            ErrorCode::kInvalidArgument, "source_fps");
      frame_time = 1.0 / options_.fps_if_unknown;
    } else {
      frame_time = exact_frame_time(time_token, frame_time);
    }
    if (frame_time > 3600.0)
      return error("frame time " + quote_token(time_token) + " s is absurd (limit 3600 s)");
    if (frame_time < 1e-4)
      return error("frame time " + quote_token(time_token) +
                   " s is below 0.0001 s (rates above 10000 fps are not supported)");
    const int header_line = scan_.line();

    // Refuse counts the file cannot hold before allocating anything: every
    // value needs at least one digit and one separator.
    const std::uint64_t min_bytes = static_cast<std::uint64_t>(frames) *
                                    static_cast<std::uint64_t>(std::max(channel_total_, 1)) * 2;
    if (frames > 0 && min_bytes > scan_.remaining() + 1)
      return error_at(header_line, "file claims " + std::to_string(frames) + " frames of " +
                                       std::to_string(channel_total_) +
                                       " values, but is too short to hold them (truncated?)");

    if (frames > 0 && channel_total_ == 0)
      return error_at(header_line,
                      "the hierarchy declares no channels, so frames cannot hold data");
    motion_.frame_time = frame_time;
    motion_.resize(static_cast<int>(frames));
    std::vector<double> values(static_cast<std::size_t>(channel_total_));
    scan_.rest_of_line();  // the rest of the Frame Time line
    for (int f = 0; f < frames; ++f) {
      // Skip blank lines; each frame is one line of exactly channel_total values.
      while (scan_.skip_blanks_to_line_end() && scan_.remaining() > 0) scan_.rest_of_line();
      if (scan_.remaining() == 0)
        return error("unexpected end of file: expected " + std::to_string(frames) +
                     " frames, found " + std::to_string(f));
      const int line = scan_.line();
      int count = 0;
      for (;;) {
        const std::string_view t = scan_.next_token_on_line();
        if (t.empty()) break;
        if (count >= channel_total_)
          return error_at(line, "frame " + std::to_string(f) + " has more than the " +
                                    std::to_string(channel_total_) +
                                    " values the hierarchy declares");
        double v = 0.0;
        if (!parse_number(t, v) || std::fabs(v) > kMaxMagnitude)
          return error_at(line, "expected a finite number, |x| <= 1e9 (frame " + std::to_string(f) +
                                    ", value " + std::to_string(count + 1) + "), found " +
                                    quote_token(t));
        values[static_cast<std::size_t>(count++)] = v;
      }
      if (count < channel_total_)
        return error_at(line, "frame " + std::to_string(f) + " has " + std::to_string(count) +
                                  " values, expected " + std::to_string(channel_total_));
      scan_.rest_of_line();
      store_frame(f, values);
    }
    if (!scan_.at_end())
      return error("data after the last of the " + std::to_string(frames) +
                   " frames declared by 'Frames:'");
    return Ok{};
  }

  void store_frame(int f, const std::vector<double>& values) {
    auto rotations = motion_.frame_rotations(f);
    auto translations = motion_.frame_translations(f);
    const Skeleton& sk = motion_.skeleton;
    for (std::size_t j = 0; j < channels_.size(); ++j) {
      const JointChannels& jc = channels_[j];
      if (jc.kinds.empty()) continue;
      float angles[3] = {0.0f, 0.0f, 0.0f};
      float position[3] = {translations[j].x, translations[j].y, translations[j].z};
      for (std::size_t c = 0; c < jc.kinds.size(); ++c) {
        const float v = static_cast<float>(values[static_cast<std::size_t>(jc.first) + c]);
        const int kind = static_cast<int>(jc.kinds[c]);
        if (kind >= 3)
          angles[kind - 3] = v;
        else
          position[kind] = v;
      }
      // rotation_orders[j] lists the rotation channels in file order (a
      // partial list completed with zero angles), so this is the product of
      // the channel rotations in the listed order, computed in double.
      rotations[j] =
          normalize(euler_to_quat({angles[0], angles[1], angles[2]}, sk.rotation_orders[j]));
      translations[j] = {position[0], position[1], position[2]};
    }
  }

  TextScanner scan_;
  const std::string& name_;
  const BvhReadOptions& options_;
  Motion motion_;
  std::vector<JointChannels> channels_;
  int channel_total_ = 0;
};

}  // namespace

Result<Motion> parse_bvh(std::string_view text, const std::string& name,
                         const BvhReadOptions& options) {
  return BvhParser(text, name, options).run();
}

Result<Motion> read_bvh(const std::string& path, const BvhReadOptions& options) {
  auto text = detail::read_text_file(path);
  if (!text) return text.error();
  return parse_bvh(*text, path, options);
}

}  // namespace fg
