#include "amc_parser.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace fg::acclaim {

namespace {

class AmcParser {
 public:
  AmcParser(std::string_view text, const std::string& name, const AsfData& asf, const Rig& rig,
            Motion& motion)
      : text_size_(text.size()), lines_(text), name_(name), asf_(asf), rig_(rig), motion_(motion) {}

  Status parse();

 private:
  Error error(const std::string& message) const { return Error{name_, lines_.line(), message}; }
  Status bone_line(const std::vector<std::string_view>& tokens);
  Status emit_frame();

  std::size_t text_size_;
  LineReader lines_;
  const std::string& name_;
  const AsfData& asf_;
  const Rig& rig_;
  Motion& motion_;
  std::vector<double> values_;      // current frame, all bones' dofs
  std::vector<int> seen_in_frame_;  // per bone: last frame number it appeared in
  bool degrees_ = true;
  bool in_frame_ = false;
  long long frame_number_ = 0;
};

Status AmcParser::bone_line(const std::vector<std::string_view>& tokens) {
  const auto it = asf_.index.find(tokens[0]);
  if (it == asf_.index.end())
    return error("unknown bone " + quote_token(tokens[0]) + " (not in the ASF)");
  const std::size_t b = static_cast<std::size_t>(it->second);
  if (!in_frame_)
    return error("bone data before the first frame number (expected a frame number line)");
  if (seen_in_frame_[b] == frame_number_)
    return error("bone '" + asf_.bones[b].name + "' appears twice in frame " +
                 std::to_string(frame_number_));
  seen_in_frame_[b] = static_cast<int>(frame_number_);
  const std::vector<Dof>& dofs = asf_.bones[b].dofs;
  if (tokens.size() - 1 != dofs.size())
    return error("bone '" + asf_.bones[b].name + "' has " + std::to_string(dofs.size()) +
                 " dof(s) in the ASF but " + std::to_string(tokens.size() - 1) + " value(s) here");
  double* out = values_.data() + rig_.value_start[b];
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    double v = 0.0;
    if (!parse_number(tokens[i + 1], v))
      return error("expected a number for " + std::string(dof_name(dofs[i])) + " of bone '" +
                   asf_.bones[b].name + "', got " + quote_token(tokens[i + 1]));
    if (std::fabs(v) > kMaxMagnitude)
      return error("value " + quote_token(tokens[i + 1]) + " of bone '" + asf_.bones[b].name +
                   "' is out of range");
    out[i] = v;
  }
  return Ok{};
}

Status AmcParser::emit_frame() {
  const Skeleton& s = rig_.skeleton;
  const std::size_t joints = static_cast<std::size_t>(s.joint_count());
  // Sparse frames could blow a small file up into a huge clip: allow about
  // one joint-frame per byte (a full HDM05 frame uses ~25 bytes per joint).
  const std::size_t frames = static_cast<std::size_t>(motion_.frame_count) + 1;
  if (frames * joints > text_size_ + (std::size_t{1} << 20) ||
      frames > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    return error("too many frames for the size of the file (most bones missing from frames?)");
  const double to_rad = degrees_ ? std::numbers::pi / 180.0 : 1.0;
  for (std::size_t j = 0; j < joints; ++j) {
    const std::size_t b = static_cast<std::size_t>(rig_.bone_of_joint[j]);
    const AsfBone& bone = asf_.bones[b];
    const double* v = values_.data() + rig_.value_start[b];
    QuatD m;
    std::array<double, 3> t{0.0, 0.0, 0.0};
    bool has_t = false;
    for (std::size_t i = 0; i < bone.dofs.size(); ++i) {
      switch (bone.dofs[i]) {
        // Each listed rotation acts after the ones before it.
        case Dof::kRx:
          m = axis_rotation(0, v[i] * to_rad) * m;
          break;
        case Dof::kRy:
          m = axis_rotation(1, v[i] * to_rad) * m;
          break;
        case Dof::kRz:
          m = axis_rotation(2, v[i] * to_rad) * m;
          break;
        case Dof::kTx:
          t[0] = v[i], has_t = true;
          break;
        case Dof::kTy:
          t[1] = v[i], has_t = true;
          break;
        case Dof::kTz:
          t[2] = v[i], has_t = true;
          break;
        case Dof::kL:
          break;
      }
    }
    motion_.rotations.push_back(to_float_normalized(rig_.axis[j] * m * rig_.axis_inv[j]));
    Vec3 translation = s.offsets[j];
    if (b == 0) {
      // Root channels are absolute positions; missing ones keep the ASF's.
      for (std::size_t i = 0; i < bone.dofs.size(); ++i) {
        const Dof d = bone.dofs[i];
        if (d == Dof::kTx) translation.x = static_cast<float>(v[i]);
        if (d == Dof::kTy) translation.y = static_cast<float>(v[i]);
        if (d == Dof::kTz) translation.z = static_cast<float>(v[i]);
      }
    } else {
      const AsfBone& parent = asf_.bones[static_cast<std::size_t>(bone.parent)];
      const auto l = std::find(parent.dofs.begin(), parent.dofs.end(), Dof::kL);
      if (l != parent.dofs.end() && bone.parent != 0) {
        const double stretch =
            values_[static_cast<std::size_t>(
                        rig_.value_start[static_cast<std::size_t>(bone.parent)]) +
                    static_cast<std::size_t>(l - parent.dofs.begin())];
        translation += normalize(to_vec3(parent.direction)) * static_cast<float>(stretch);
      }
      if (has_t) {
        const QuatD c = rig_.axis[j];
        const QuatD p = c * QuatD{0.0, t[0], t[1], t[2]} * rig_.axis_inv[j];
        translation +=
            Vec3{static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
      }
    }
    if (!is_finite(translation)) return error("translation out of range");
    motion_.translations.push_back(translation);
  }
  ++motion_.frame_count;
  return Ok{};
}

Status AmcParser::parse() {
  degrees_ = asf_.angles_in_degrees;
  values_.assign(static_cast<std::size_t>(rig_.value_count), 0.0);
  seen_in_frame_.assign(asf_.bones.size(), -1);
  while (const std::vector<std::string_view>* tokens = lines_.next()) {
    const std::string_view first = tokens->front();
    if (first.front() == ':') {
      if (tokens->size() > 1)
        return error("unexpected " + quote_token((*tokens)[1]) + " after " + quote_token(first));
      const std::string key = lower(first);
      if (in_frame_) return error("keyword " + quote_token(first) + " after the first frame");
      if (key == ":fully-specified") continue;
      if (key == ":degrees") {
        degrees_ = true;
      } else if (key == ":radians") {
        degrees_ = false;
      } else {
        return error("unknown AMC keyword " + quote_token(first) +
                     " (expected :FULLY-SPECIFIED, :DEGREES or :RADIANS)");
      }
      continue;
    }
    long long number = 0;
    if (tokens->size() == 1 && parse_int(first, number)) {
      if (number < 0 || number >= std::numeric_limits<int>::max())
        return error("frame number " + quote_token(first) + " is out of range");
      if (in_frame_) {
        if (number != frame_number_ + 1)
          return error("frame number " + quote_token(first) + " does not follow frame " +
                       std::to_string(frame_number_) + " (expected " +
                       std::to_string(frame_number_ + 1) + ")");
        if (auto e = emit_frame(); !e) return e;
      }
      in_frame_ = true;
      frame_number_ = number;
      continue;
    }
    if (parse_int(first, number))
      return error("expected a frame number alone on its line, found extra " +
                   quote_token((*tokens)[1]));
    if (auto e = bone_line(*tokens); !e) return e;
  }
  if (!in_frame_) return error("no frames in the AMC file (expected a frame number line)");
  return emit_frame();
}

}  // namespace

Status parse_amc(std::string_view text, const std::string& name, const AsfData& asf, const Rig& rig,
                 Motion& motion) {
  AmcParser parser(text, name, asf, rig, motion);
  return parser.parse();
}

}  // namespace fg::acclaim
