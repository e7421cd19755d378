#include "cli_common.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "fatgraph/core/output_guard.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/io/fbx_writer.h"
#include "fatgraph/io/gltf_writer.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/offline/synthetic_walk.h"

namespace fg::cli {

std::optional<double> parse_cli_number(std::string_view text) {
  // Only what a decimal number is made of: this keeps out "nan", "inf",
  // hexadecimal and spaces, which std::from_chars or CLI11 would take.
  if (text.empty() || text.size() > 400 || text.front() == '+' ||
      text.find_first_not_of("0123456789.-+eE") != std::string_view::npos)
    return std::nullopt;
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(x))
    return std::nullopt;
  return x;
}

namespace {

// The typed text for a message: at most 40 characters.
std::string shown(const std::string& text) {
  return "'" + text.substr(0, 40) + (text.size() > 40 ? "...'" : "'");
}

}  // namespace

CLI::Validator positive_number(double max, const std::string& what) {
  return CLI::Validator(
      [max, what](std::string& text) -> std::string {
        const std::optional<double> x = parse_cli_number(text);
        // NaN would pass a plain "> 0" test, and "0 = default" would hide it.
        if (!x || !(*x > 0.0 && *x <= max)) {
          std::ostringstream range;
          range << "expected " << what << " above 0 and at most " << max << ", got " << shown(text);
          return range.str();
        }
        return {};
      },
      "POSITIVE");
}

std::string decimal_text(double v) {
  std::ostringstream text;
  text << v;
  return text.str();
}

CLI::Validator number_in(double min, double max, const std::string& what) {
  return CLI::Validator(
      [min, max, what](std::string& text) -> std::string {
        const std::optional<double> x = parse_cli_number(text);
        if (!x || !(*x >= min && *x <= max)) {
          std::ostringstream range;
          range << "expected " << what << " from " << min << " to " << max
                << " (a decimal number), got " << shown(text);
          return range.str();
        }
        return {};
      },
      "NUMBER");
}

CLI::Validator count_in(std::int64_t min, std::int64_t max) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        std::int64_t x = 0;
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        const auto [ptr, ec] =
            digits ? std::from_chars(text.data(), text.data() + text.size(), x)
                   : std::from_chars_result{text.data(), std::errc::invalid_argument};
        if (ec != std::errc() || ptr != text.data() + text.size() || x < min || x > max)
          return "expected a whole number from " + std::to_string(min) + " to " +
                 std::to_string(max) + ", got " + shown(text);
        return {};
      },
      "N");
}

CLI::Validator seed_number(std::uint64_t max) {
  return CLI::Validator(
      [max](std::string& text) -> std::string {
        std::uint64_t x = 0;
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        const auto [ptr, ec] =
            digits ? std::from_chars(text.data(), text.data() + text.size(), x)
                   : std::from_chars_result{text.data(), std::errc::invalid_argument};
        if (ec != std::errc() || ptr != text.data() + text.size() || x > max)
          return "expected a seed: a whole number from 0 to " + std::to_string(max) + ", got " +
                 shown(text);
        return {};
      },
      "SEED");
}

CLI::Validator whole_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) return {};
        return "expected a whole number (0 or more), got '" + text.substr(0, 40) + "'";
      },
      "N");
}

CLI::Validator frame_ref_check() {
  return CLI::Validator(
      [](std::string& text) {
        const Status syntax = check_frame_ref_syntax(text);
        return syntax ? std::string() : syntax.error().message;
      },
      "CLIP:FRAME");
}

void add_threads_option(CLI::App& command, int& threads) {
  command.add_option("--threads", threads, "Threads that compute (default: all cores)")
      ->check(count_in(0, kMaxThreads));  // no sign, no hexadecimal
}

bool same_file(const std::string& a, const std::string& b) { return is_same_file(a, b); }

int refuse_output_over_inputs(const std::string& option, const std::string& output,
                              const std::vector<std::string>& inputs) {
  const Status s = check_output_is_no_input(output, inputs);
  if (s) return 0;
  fail(s.error().to_string() + " (option " + option + ")");
  return 2;  // a usage error: the command line names the same file twice
}

std::vector<std::string> project_inputs(const std::string& project_path, const Project& project) {
  std::vector<std::string> files{project_path, project.skeleton};
  for (const ProjectClip& c : project.clips) {
    files.push_back(c.path);
    files.push_back(c.asf);
  }
  return files;
}

void add_import_options(CLI::App& command, ImportArgs& args) {
  command
      .add_option("--scale", args.scale,
                  "Metres per file unit, or 'auto' to detect it from the character's height")
      ->default_val("auto");
  command.add_option("--fps", args.fps, "Resample to this frame rate (frames per second)")
      ->check(positive_number(kMaxFps, "a frame rate"));
  command
      .add_option("--source-fps", args.source_fps,
                  "The file's own rate when it does not store one (AMC; BVH with 'Frame Time: 0')")
      ->check(positive_number(kMaxFps, "a frame rate"));
  command.add_option("--asf", args.asf,
                     "Skeleton (.asf) for an AMC file (default: found beside it)");
  command
      .add_option("--up", args.up,
                  "The file's up axis: y, or z to turn a Z-up file to Y-up ('info' tells)")
      ->check(CLI::IsMember({"y", "z"}))
      ->default_val("y");
}

Result<ImportOptions> to_import_options(const ImportArgs& args) {
  ImportOptions o;
  if (args.scale != "auto") {
    const std::optional<double> s = parse_cli_number(args.scale);
    if (!s || !(*s > 0.0))
      return Error{"--scale", 0, "expected a positive number or 'auto', got '" + args.scale + "'"};
    o.scale = *s;
  }
  if (args.fps != 0.0) o.fps = args.fps;
  if (args.source_fps != 0.0) o.source_fps = args.source_fps;
  o.asf_path = args.asf;
  o.up = args.up == "z" ? UpAxis::kZ : UpAxis::kY;
  return o;
}

Result<MotionOutput> motion_output(const std::string& path, bool skin, const std::string& units) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  MotionOutput out;
  out.path = path;
  out.skin = skin;
  if (ext == ".gltf" || ext == ".glb") {
    out.gltf = true;
    if (!units.empty() && units != "m")
      return Error{path, 0, "glTF lengths are metres: --units " + units + " is for BVH output",
                   ErrorCode::kInvalidArgument};
    return out;
  }
  if (ext == ".fbx") {
    out.fbx = true;
    if (skin)
      return Error{path, 0, "--skin adds a figure to glTF output (.gltf, .glb), not to FBX",
                   ErrorCode::kInvalidArgument};
    if (!units.empty() && units != "cm")
      return Error{path, 0,
                   "FBX lengths are written in centimetres, FBX's unit: --units " + units +
                       " is for BVH output",
                   ErrorCode::kInvalidArgument};
    return out;
  }
  if (ext != ".bvh")
    return Error{path, 0,
                 "the output's extension picks the format: .bvh, .fbx, .gltf or .glb, not '" +
                     (ext.empty() ? std::string("no extension") : ext) + "'",
                 ErrorCode::kInvalidArgument};
  if (skin)
    return Error{path, 0, "--skin adds a figure to glTF output (.gltf, .glb); BVH holds none",
                 ErrorCode::kInvalidArgument};
  out.unit_scale = units == "cm" ? 100.0 : units == "mm" ? 1000.0 : 1.0;
  return out;
}

Status save_motion(const MotionOutput& out, const Motion& m) {
  if (out.gltf) return save_gltf(out.path, m, {.skin = out.skin});
  if (out.fbx) return save_fbx(out.path, m);
  return save_bvh(out.path, m, {.unit_scale = out.unit_scale});
}

Result<ImportedMotion> load(const std::string& path, const ImportArgs& args) {
  auto options = to_import_options(args);
  if (!options) return options.error();
  return import_motion(path, *options);
}

Motion synthetic_bench_clip(double seconds, double fps) {
  SyntheticWalkOptions o;
  o.fps = fps;
  o.seed = 2026;
  // About 1.9 steps per second; the options' limits keep this in range.
  o.steps = std::clamp(static_cast<int>(std::ceil(seconds * 1.9)) + 2, 2, 100000);
  auto walk = generate_synthetic_walk(o);
  return walk ? std::move(walk->motion) : Motion{};
}

namespace {
const CLI::App* running_command = nullptr;
}  // namespace

void set_running_command(const CLI::App* command) { running_command = command; }

std::string flag_for_field(const std::string& field) {
  if (field.empty() || running_command == nullptr) return {};
  std::string flag = "--" + field;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return running_command->get_option_no_throw(flag) != nullptr ? flag : std::string();
}

int fail(const Error& error) {
  const std::string flag = flag_for_field(error.field);
  // An error of no file is about what the user asked for: the message alone.
  const std::string text = error.file.empty() ? error.message : error.to_string();
  return fail(text + (flag.empty() ? std::string() : " (option " + flag + ")"));
}

int fail(const std::string& message) {
  // One line whatever a file name or value holds, and never a screenful.
  constexpr std::size_t kMaxMessage = 2000;
  std::string line;
  for (const char c : message.substr(0, kMaxMessage))
    line += c == '\n' ? std::string("\\n") : c == '\r' ? std::string("\\r") : std::string(1, c);
  if (message.size() > kMaxMessage) line += "... (message cut)";
  std::cerr << "fatgraph: error: " << line << "\n";
  return 1;
}

namespace {

// Copies `s` with every byte that is not part of a UTF-8 sequence written
// as the text "\xNN": JSON must be UTF-8, and names in files need not be.
std::string utf8_or_escaped(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = b(i);
    std::size_t n = c < 0x80                 ? 1
                    : c >= 0xC2 && c <= 0xDF ? 2
                    : c >= 0xE0 && c <= 0xEF ? 3
                    : c >= 0xF0 && c <= 0xF4 ? 4
                                             : 0;
    bool ok = n > 0 && i + n <= s.size();
    for (std::size_t k = 1; ok && k < n; ++k) ok = b(i + k) >= 0x80 && b(i + k) <= 0xBF;
    // Overlong forms, surrogates and code points above U+10FFFF.
    if (ok && n == 3 && ((c == 0xE0 && b(i + 1) < 0xA0) || (c == 0xED && b(i + 1) > 0x9F)))
      ok = false;
    if (ok && n == 4 && ((c == 0xF0 && b(i + 1) < 0x90) || (c == 0xF4 && b(i + 1) > 0x8F)))
      ok = false;
    if (ok) {
      out.append(s, i, n);
      i += n;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
      ++i;
    }
  }
  return out;
}

}  // namespace

nlohmann::json utf8_json(const nlohmann::json& j) {
  if (j.is_string()) return utf8_or_escaped(j.get_ref<const std::string&>());
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j) out.push_back(utf8_json(v));
    return out;
  }
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, v] : j.items()) out[utf8_or_escaped(k)] = utf8_json(v);
    return out;
  }
  return j;
}

double json_number(float f) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, f);
  double d = 0.0;
  std::from_chars(buf, end, d);
  return d;
}

void print_json(const nlohmann::json& j) { std::cout << utf8_json(j).dump(2) << "\n"; }

std::string cpu_model_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

}  // namespace fg::cli
