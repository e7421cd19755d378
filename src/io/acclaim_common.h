// Acclaim ASF/AMC: what the ASF parser, the rig and the AMC parser share
// (private to fatgraph::core).
//
// Conventions (the Acclaim documentation writes row vectors, v' = v * L with
// L = C^-1 * M * C * B; translated here to column vectors):
//  - An ASF rotation order lists the rotations in the order they act on a
//    vector: `axis ax ay az XYZ` is C = Rz(az) * Ry(ay) * Rx(ax), and dof
//    `rx ry rz` is M = Rz * Ry * Rx. In fg's Euler naming (product in listed
//    order) that is the reversed order, kZYX. Checked on the HDM05 files: with
//    this reading C's y axis runs along every limb bone (femur, humerus,
//    wrist, ...), which is how Vicon sets up the axes; the other reading does
//    not line them up.
//  - Directions and axes are given in world coordinates of the rest pose, in
//    which every local rotation is the identity, so a bone's local rotation is
//    C * M * C^-1 and its children's offset is direction * length.
//  - Root: `order` lists its channels (rotations composed as for a dof line),
//    `axis` is the order of the `orientation` angles, which play the role of C.
//  - Bone translation dofs (tx ty tz) move the bone's start along C's axes;
//    `l` stretches the bone (moves its children, not its End Site).
//  - A bone missing from an AMC frame keeps its values of the previous frame
//    (zero in the first frame): a dropped line does not snap to the rest pose.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fatgraph/core/euler.h"
#include "fatgraph/core/quat.h"
#include "fatgraph/core/vec3.h"
#include "text_scanner.h"

namespace fg::acclaim {

using detail::parse_int;
using detail::parse_number;
using detail::quote_token;
using detail::TextScanner;

inline constexpr int kMaxBones = 1024;
// Larger magnitudes are garbage, not motion; they would only lose all float
// precision further down.
inline constexpr double kMaxMagnitude = 1e9;

enum class Dof { kRx, kRy, kRz, kTx, kTy, kTz, kL };

inline std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

inline std::optional<Dof> parse_dof(std::string_view token) {
  static constexpr std::array<std::pair<std::string_view, Dof>, 7> kNames = {{{"rx", Dof::kRx},
                                                                              {"ry", Dof::kRy},
                                                                              {"rz", Dof::kRz},
                                                                              {"tx", Dof::kTx},
                                                                              {"ty", Dof::kTy},
                                                                              {"tz", Dof::kTz},
                                                                              {"l", Dof::kL}}};
  for (const auto& [name, dof] : kNames) {
    if (iequals(token, name)) return dof;
  }
  return std::nullopt;
}

inline std::string_view dof_name(Dof dof) {
  switch (dof) {
    case Dof::kRx:
      return "rx";
    case Dof::kRy:
      return "ry";
    case Dof::kRz:
      return "rz";
    case Dof::kTx:
      return "tx";
    case Dof::kTy:
      return "ty";
    case Dof::kTz:
      return "tz";
    case Dof::kL:
      return "l";
  }
  return "?";
}

// An ASF order such as "XYZ" (acting first to last) as an fg order (matrix
// product in listed order): the letters reversed.
inline std::optional<RotationOrder> parse_acclaim_order(std::string_view letters) {
  if (letters.size() != 3) return std::nullopt;
  const std::string reversed{letters[2], letters[1], letters[0]};
  return parse_rotation_order(reversed);
}

// Double-precision quaternion for composing the per-frame rotations.
struct QuatD {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

inline QuatD operator*(const QuatD& a, const QuatD& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline QuatD axis_rotation(int axis, double angle_rad) {
  const double s = std::sin(0.5 * angle_rad);
  QuatD q{std::cos(0.5 * angle_rad), 0.0, 0.0, 0.0};
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = s;
  return q;
}

inline QuatD to_double(Quat q) { return {q.w, q.x, q.y, q.z}; }

inline Quat to_float_normalized(const QuatD& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(n > 0.0) || !std::isfinite(n)) return quat_identity();
  return {static_cast<float>(q.w / n), static_cast<float>(q.x / n), static_cast<float>(q.y / n),
          static_cast<float>(q.z / n)};
}

inline Vec3 to_vec3(const std::array<double, 3>& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

// The non-empty, non-comment lines of a text as token lists. '#' starts a
// comment that runs to the end of the line.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : scanner_(text) {}

  // Tokens of the next line that has any, or nullptr at the end of the text.
  const std::vector<std::string_view>* next() {
    while (!scanner_.at_end()) {
      line_ = scanner_.line();
      tokens_.clear();
      for (std::string_view t = scanner_.next_token_on_line(); !t.empty();
           t = scanner_.next_token_on_line()) {
        if (t.front() == '#') break;
        tokens_.push_back(t);
      }
      scanner_.rest_of_line();
      if (!tokens_.empty()) return &tokens_;
    }
    return nullptr;  // line() stays at the last line, for "file ends inside ..."
  }
  // Line of the tokens last returned (at the end: the last non-blank line).
  int line() const { return line_; }

 private:
  TextScanner scanner_;
  std::vector<std::string_view> tokens_;
  int line_ = 1;
};

}  // namespace fg::acclaim
