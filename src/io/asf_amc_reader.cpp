// Acclaim ASF/AMC reader: the public entry points. The ASF parser and rig
// are in asf_parser.*, the AMC parser in amc_parser.*, what they share (and
// the axis conventions) in acclaim_common.h.
#include "fatgraph/io/asf_amc_reader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <vector>

#include "amc_parser.h"
#include "asf_parser.h"

namespace fg {

namespace {

using namespace acclaim;

constexpr std::uint64_t kMaxAsfBytes = 64ull << 20;
constexpr double kDefaultFps = 120.0;

double fps_from_name(const std::string& amc_name) {
  const std::string stem = std::filesystem::path(amc_name).stem().string();
  const std::size_t underscore = stem.rfind('_');
  if (underscore == std::string::npos) return kDefaultFps;
  const std::string_view digits = std::string_view(stem).substr(underscore + 1);
  if (digits.empty() || digits.size() > 6 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return kDefaultFps;
  long long fps = 0;
  if (!parse_int(digits, fps) || fps <= 0) return kDefaultFps;
  return static_cast<double>(fps);
}

}  // namespace

Result<AsfAmcClip> parse_asf_amc(std::string_view asf_text, const std::string& asf_name,
                                 std::string_view amc_text, const std::string& amc_name,
                                 const AsfAmcReadOptions& options) {
  if (!(options.fps >= 0.0) || !std::isfinite(options.fps))
    return Error{amc_name, 0, "frame rate option must be positive (or 0 for automatic)"};
  Result<AsfData> asf = parse_asf(asf_text, asf_name);
  if (!asf) return asf.error();
  const Rig rig = build_rig(*asf);
  if (const Status valid = validate_skeleton(rig.skeleton); !valid)
    return Error{asf_name, 0, "invalid skeleton: " + valid.error().message};

  AsfAmcClip clip;
  clip.length_unit_m = 0.0254 / asf->length_unit;
  Motion& motion = clip.motion;
  motion.skeleton = rig.skeleton;
  motion.source = amc_name;
  const double fps = options.fps > 0.0 ? options.fps : fps_from_name(amc_name);
  motion.frame_time = 1.0 / fps;
  if (auto e = parse_amc(amc_text, amc_name, *asf, rig, motion); !e) return e.error();
  if (const Status valid = validate_motion(motion); !valid)
    return Error{amc_name, 0, "invalid motion: " + valid.error().message};
  return clip;
}

Result<AsfSkeleton> read_asf_skeleton(const std::string& asf_path) {
  Result<std::string> asf_text = detail::read_text_file(asf_path, kMaxAsfBytes);
  if (!asf_text) return asf_text.error();
  Result<AsfData> asf = parse_asf(*asf_text, asf_path);
  if (!asf) return asf.error();
  AsfSkeleton out;
  out.skeleton = build_rig(*asf).skeleton;
  if (const Status valid = validate_skeleton(out.skeleton); !valid)
    return Error{asf_path, 0, "invalid skeleton: " + valid.error().message};
  out.length_unit_m = 0.0254 / asf->length_unit;
  return out;
}

Result<AsfAmcClip> read_asf_amc(const std::string& asf_path, const std::string& amc_path,
                                const AsfAmcReadOptions& options) {
  std::string asf_file = asf_path;
  if (asf_file.empty()) {
    asf_file = find_asf_for_amc(amc_path);
    if (asf_file.empty())
      return Error{amc_path, 0,
                   "no ASF given, and no single matching .asf file found next to the AMC"};
  }
  Result<std::string> asf_text = detail::read_text_file(asf_file, kMaxAsfBytes);
  if (!asf_text) return asf_text.error();
  Result<std::string> amc_text = detail::read_text_file(amc_path);
  if (!amc_text) return amc_text.error();
  return parse_asf_amc(*asf_text, asf_file, *amc_text, amc_path, options);
}

std::string find_asf_for_amc(const std::string& amc_path) {
  namespace fs = std::filesystem;
  const fs::path amc(amc_path);
  const fs::path dir = amc.parent_path();
  const std::string amc_name = lower(amc.filename().string());
  std::error_code ec;
  fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec);
  if (ec) return {};
  std::vector<std::string> asfs;
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) return {};
    const fs::path& p = it->path();
    if (!iequals(p.extension().string(), ".asf")) continue;
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec)) continue;
    asfs.push_back(p.filename().string());
  }
  std::string best;
  std::size_t best_length = 0;
  bool ambiguous = false;
  for (const std::string& name : asfs) {
    const std::string stem = lower(fs::path(name).stem().string());
    if (stem.empty() || amc_name.compare(0, stem.size(), stem) != 0) continue;
    if (stem.size() > best_length) {
      best = name;
      best_length = stem.size();
      ambiguous = false;
    } else if (stem.size() == best_length) {
      ambiguous = true;
    }
  }
  if (best.empty() && asfs.size() == 1) best = asfs.front();
  if (best.empty() || ambiguous) return {};
  return (dir / best).string();
}

}  // namespace fg
