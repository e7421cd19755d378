#include "cli_common.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>

#include "fatgraph/offline/synthetic_walk.h"

namespace fg::cli {

void add_import_options(CLI::App& command, ImportArgs& args) {
  command
      .add_option("--scale", args.scale,
                  "Metres per file unit, or 'auto' to detect it from the character's height")
      ->default_val("auto");
  command.add_option("--fps", args.fps, "Resample to this frame rate (frames per second)");
  command.add_option(
      "--source-fps", args.source_fps,
      "The file's own rate when it does not store one (AMC; BVH with 'Frame Time: 0')");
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
    double s = 0.0;
    const auto [ptr, ec] =
        std::from_chars(args.scale.data(), args.scale.data() + args.scale.size(), s);
    if (ec != std::errc() || ptr != args.scale.data() + args.scale.size() || !std::isfinite(s) ||
        s <= 0.0)
      return Error{"--scale", 0, "expected a positive number or 'auto', got '" + args.scale + "'"};
    o.scale = s;
  }
  if (args.fps != 0.0) o.fps = args.fps;
  if (args.source_fps != 0.0) o.source_fps = args.source_fps;
  o.asf_path = args.asf;
  o.up = args.up == "z" ? UpAxis::kZ : UpAxis::kY;
  return o;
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

int fail(const Error& error) { return fail(error.to_string()); }

int fail(const std::string& message) {
  std::cerr << "fatgraph: error: " << message << "\n";
  return 1;
}

double json_number(float f) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, f);
  double d = 0.0;
  std::from_chars(buf, end, d);
  return d;
}

void print_json(const nlohmann::json& j) { std::cout << j.dump(2) << "\n"; }

}  // namespace fg::cli
