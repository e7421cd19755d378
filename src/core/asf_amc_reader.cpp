// Acclaim ASF/AMC reader.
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
#include "fatgraph/core/asf_amc_reader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <system_error>
#include <utility>
#include <vector>

#include "fatgraph/core/euler.h"
#include "fatgraph/core/quat.h"
#include "fatgraph/core/skeleton.h"
#include "text_scanner.h"

namespace fg {

namespace {

using detail::parse_int;
using detail::parse_number;
using detail::quote_token;
using detail::TextScanner;

constexpr int kMaxBones = 1024;
// Larger magnitudes are garbage, not motion; they would only lose all float
// precision further down.
constexpr double kMaxMagnitude = 1e9;
constexpr std::uint64_t kMaxAsfBytes = 64ull << 20;
constexpr double kDefaultFps = 120.0;

enum class Dof { kRx, kRy, kRz, kTx, kTy, kTz, kL };

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

std::optional<Dof> parse_dof(std::string_view token) {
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

std::string_view dof_name(Dof dof) {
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
std::optional<RotationOrder> parse_acclaim_order(std::string_view letters) {
  if (letters.size() != 3) return std::nullopt;
  const std::string reversed{letters[2], letters[1], letters[0]};
  return parse_rotation_order(reversed);
}

// Double-precision quaternion for composing the per-frame rotations.
struct QuatD {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

QuatD operator*(const QuatD& a, const QuatD& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

QuatD axis_rotation(int axis, double angle_rad) {
  const double s = std::sin(0.5 * angle_rad);
  QuatD q{std::cos(0.5 * angle_rad), 0.0, 0.0, 0.0};
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = s;
  return q;
}

QuatD to_double(Quat q) { return {q.w, q.x, q.y, q.z}; }

Quat to_float_normalized(const QuatD& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(n > 0.0) || !std::isfinite(n)) return quat_identity();
  return {static_cast<float>(q.w / n), static_cast<float>(q.x / n), static_cast<float>(q.y / n),
          static_cast<float>(q.z / n)};
}

Vec3 to_vec3(const std::array<double, 3>& v) {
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

// One ASF bone; index 0 is the root.
struct AsfBone {
  std::string name;
  int line = 0;  // where it was defined
  std::array<double, 3> direction{0.0, 0.0, 0.0};
  double length = 0.0;
  bool has_direction = false;
  bool has_length = false;
  std::array<double, 3> axis{0.0, 0.0, 0.0};  // degrees
  RotationOrder axis_order = RotationOrder::kZYX;
  std::vector<Dof> dofs;
  int parent = -1;
  int parent_line = 0;  // hierarchy line naming it as a child
  std::vector<int> children;
};

struct AsfData {
  std::vector<AsfBone> bones;  // [0] = root
  std::map<std::string, int, std::less<>> index;
  double length_unit = 1.0;  // `:units length`
  bool angles_in_degrees = true;
  std::array<double, 3> root_position{0.0, 0.0, 0.0};
};

class AsfParser {
 public:
  AsfParser(std::string_view text, const std::string& name) : lines_(text), name_(name) {}

  Result<AsfData> parse();

 private:
  enum class Section { kNone, kHeader, kUnits, kSkipped, kRoot, kBonedata, kHierarchy };

  Error error(const std::string& message) const { return Error{name_, lines_.line(), message}; }
  Error error_at(int line, const std::string& message) const { return Error{name_, line, message}; }

  // Parses `count` numbers starting at tokens[first]; exactly that many must
  // follow the keyword unless `extra_allowed`.
  std::optional<Error> numbers(const std::vector<std::string_view>& tokens, std::size_t first,
                               std::size_t count, double* out, bool extra_allowed = false) const;
  std::optional<Error> keyword(const std::vector<std::string_view>& tokens);
  std::optional<Error> units_line(const std::vector<std::string_view>& tokens);
  std::optional<Error> root_line(const std::vector<std::string_view>& tokens);
  std::optional<Error> bone_line(const std::vector<std::string_view>& tokens);
  std::optional<Error> limits(const std::vector<std::string_view>& tokens);
  std::optional<Error> finish_bone();
  std::optional<Error> hierarchy_line(const std::vector<std::string_view>& tokens);
  std::optional<Error> connect();

  LineReader lines_;
  const std::string& name_;
  AsfData data_;
  Section section_ = Section::kNone;
  bool seen_root_ = false;
  bool seen_hierarchy_ = false;
  bool in_block_ = false;  // inside begin/end of a bone or the hierarchy
  int block_line_ = 0;
  bool hierarchy_done_ = false;
};

std::optional<Error> AsfParser::numbers(const std::vector<std::string_view>& tokens,
                                        std::size_t first, std::size_t count, double* out,
                                        bool extra_allowed) const {
  const std::string key(tokens[0]);
  if (tokens.size() < first + count)
    return error("expected " + std::to_string(count) + " number(s) after '" + key + "', got " +
                 std::to_string(tokens.size() - first));
  if (!extra_allowed && tokens.size() > first + count)
    return error("expected " + std::to_string(count) + " number(s) after '" + key +
                 "', found extra " + quote_token(tokens[first + count]));
  for (std::size_t i = 0; i < count; ++i) {
    double v = 0.0;
    if (!parse_number(tokens[first + i], v))
      return error("expected a number after '" + key + "', got " + quote_token(tokens[first + i]));
    if (std::fabs(v) > kMaxMagnitude)
      return error("value " + quote_token(tokens[first + i]) + " after '" + key +
                   "' is out of range");
    out[i] = v;
  }
  return std::nullopt;
}

std::optional<Error> AsfParser::keyword(const std::vector<std::string_view>& tokens) {
  if (in_block_ && section_ == Section::kBonedata)
    return error("keyword " + quote_token(tokens[0]) + " inside the bone block begun on line " +
                 std::to_string(block_line_) + " (missing 'end')");
  if (in_block_ && section_ == Section::kHierarchy)
    return error("keyword " + quote_token(tokens[0]) + " inside the hierarchy begun on line " +
                 std::to_string(block_line_) + " (missing 'end')");
  const std::string key = lower(tokens[0]);
  if (key == ":version" || key == ":name") {
    section_ = Section::kHeader;
  } else if (key == ":units") {
    section_ = Section::kUnits;
  } else if (key == ":documentation" || key == ":skin") {
    section_ = Section::kSkipped;
    return std::nullopt;  // free text may follow on the same line
  } else if (key == ":root") {
    if (seen_root_) return error("second ':root' section");
    seen_root_ = true;
    section_ = Section::kRoot;
  } else if (key == ":bonedata") {
    section_ = Section::kBonedata;
  } else if (key == ":hierarchy") {
    if (seen_hierarchy_) return error("second ':hierarchy' section");
    seen_hierarchy_ = true;
    section_ = Section::kHierarchy;
  } else {
    return error("unknown ASF keyword " + quote_token(tokens[0]) +
                 " (expected :version, :name, :units, :documentation, :root, :bonedata or "
                 ":hierarchy)");
  }
  if (section_ != Section::kHeader && tokens.size() > 1)
    return error("unexpected " + quote_token(tokens[1]) + " after '" + std::string(tokens[0]) +
                 "'");
  return std::nullopt;
}

std::optional<Error> AsfParser::units_line(const std::vector<std::string_view>& tokens) {
  const std::string key = lower(tokens[0]);
  if (key == "mass") {
    double v = 0.0;
    return numbers(tokens, 1, 1, &v);
  }
  if (key == "length") {
    double v = 0.0;
    if (auto e = numbers(tokens, 1, 1, &v)) return e;
    if (!(v > 0.0)) return error("':units length' must be positive, got " + quote_token(tokens[1]));
    data_.length_unit = v;
    return std::nullopt;
  }
  if (key == "angle") {
    if (tokens.size() != 2) return error("expected 'angle deg' or 'angle rad'");
    const std::string unit = lower(tokens[1]);
    if (unit == "deg" || unit == "degrees") {
      data_.angles_in_degrees = true;
    } else if (unit == "rad" || unit == "radians") {
      data_.angles_in_degrees = false;
    } else {
      return error("expected 'deg' or 'rad' after 'angle', got " + quote_token(tokens[1]));
    }
    return std::nullopt;
  }
  return error("unknown entry " + quote_token(tokens[0]) +
               " in ':units' (expected mass, length or angle)");
}

std::optional<Error> AsfParser::root_line(const std::vector<std::string_view>& tokens) {
  AsfBone& root = data_.bones[0];
  const std::string key = lower(tokens[0]);
  if (key == "order") {
    root.dofs.clear();
    for (std::size_t i = 1; i < tokens.size(); ++i) {
      const std::string t = lower(tokens[i]);
      const std::optional<Dof> dof = t.size() == 2 && t[0] != 'l' ? parse_dof(t) : std::nullopt;
      if (!dof)
        return error("expected TX, TY, TZ, RX, RY or RZ in the root's 'order', got " +
                     quote_token(tokens[i]));
      if (std::find(root.dofs.begin(), root.dofs.end(), *dof) != root.dofs.end())
        return error("channel " + quote_token(tokens[i]) + " appears twice in the root's 'order'");
      root.dofs.push_back(*dof);
    }
    return std::nullopt;
  }
  if (key == "axis") {
    const std::optional<RotationOrder> order =
        tokens.size() == 2 ? parse_acclaim_order(tokens[1]) : std::nullopt;
    if (!order) return error("expected a rotation order such as 'XYZ' after the root's 'axis'");
    root.axis_order = *order;
    return std::nullopt;
  }
  if (key == "position") return numbers(tokens, 1, 3, data_.root_position.data());
  if (key == "orientation") return numbers(tokens, 1, 3, root.axis.data());
  return error("unknown entry " + quote_token(tokens[0]) +
               " in ':root' (expected order, axis, position or orientation)");
}

std::optional<Error> AsfParser::limits(const std::vector<std::string_view>& first_line) {
  // Pairs "(lo hi)", one per dof, possibly spread over several lines; the
  // values are not used but must be well formed.
  const std::size_t wanted = data_.bones.back().dofs.size();
  const int limits_line = lines_.line();
  if (wanted == 0) return error("'limits' before 'dof' (or for a bone without dofs)");
  std::string text;
  for (std::size_t i = 1; i < first_line.size(); ++i) (text += first_line[i]) += ' ';
  std::size_t pairs = 0;
  for (;;) {
    // Count complete "( a b )" groups in what we have so far.
    std::string spaced;
    for (char c : text) {
      if (c == '(' || c == ')') {
        spaced += ' ';
        spaced += c;
        spaced += ' ';
      } else {
        spaced += c;
      }
    }
    TextScanner s(spaced);
    pairs = 0;
    for (std::string_view t = s.next_token(); !t.empty(); t = s.next_token()) {
      if (t != "(") return error("expected '(' in 'limits', got " + quote_token(t));
      std::array<std::string_view, 3> rest = {s.next_token(), s.next_token(), s.next_token()};
      if (rest[2].empty()) break;  // incomplete pair: may continue next line
      if (rest[2] != ")")
        return error("expected '(min max)' in 'limits', got " + quote_token(rest[2]));
      for (int k = 0; k < 2; ++k) {
        double v = 0.0;
        const std::string l = lower(rest[k]);
        if (l != "inf" && l != "-inf" && l != "+inf" && !parse_number(rest[k], v))
          return error("expected a number or inf in 'limits', got " + quote_token(rest[k]));
      }
      ++pairs;
    }
    if (pairs >= wanted) break;
    const std::vector<std::string_view>* next = lines_.next();
    if (next == nullptr || next->front().front() != '(')
      return error_at(limits_line, "'limits' has " + std::to_string(pairs) + " pair(s) for " +
                                       std::to_string(wanted) + " dof(s)");
    for (std::string_view t : *next) (text += t) += ' ';
  }
  if (pairs > wanted)
    return error("'limits' has " + std::to_string(pairs) + " pairs for " + std::to_string(wanted) +
                 " dof(s)");
  return std::nullopt;
}

std::optional<Error> AsfParser::bone_line(const std::vector<std::string_view>& tokens) {
  if (!in_block_) {
    if (iequals(tokens[0], "begin")) {
      if (tokens.size() > 1)
        return error("unexpected " + quote_token(tokens[1]) + " after 'begin'");
      if (static_cast<int>(data_.bones.size()) > kMaxBones)
        return error("more than " + std::to_string(kMaxBones) + " bones");
      in_block_ = true;
      block_line_ = lines_.line();
      data_.bones.emplace_back();
      data_.bones.back().line = block_line_;
      return std::nullopt;
    }
    return error("expected 'begin' of a bone in ':bonedata', got " + quote_token(tokens[0]));
  }
  AsfBone& bone = data_.bones.back();
  const std::string key = lower(tokens[0]);
  if (key == "end") {
    if (tokens.size() > 1) return error("unexpected " + quote_token(tokens[1]) + " after 'end'");
    return finish_bone();
  }
  if (key == "id") {
    long long id = 0;
    if (tokens.size() != 2 || !parse_int(tokens[1], id))
      return error("expected an integer after 'id'");
    return std::nullopt;
  }
  if (key == "name") {
    if (tokens.size() != 2) return error("expected one bone name after 'name'");
    bone.name = std::string(tokens[1]);
    return std::nullopt;
  }
  if (key == "direction") {
    bone.has_direction = true;
    return numbers(tokens, 1, 3, bone.direction.data());
  }
  if (key == "length") {
    bone.has_length = true;
    if (auto e = numbers(tokens, 1, 1, &bone.length)) return e;
    if (bone.length < 0.0) return error("bone length is negative: " + quote_token(tokens[1]));
    return std::nullopt;
  }
  if (key == "axis") {
    if (auto e = numbers(tokens, 1, 3, bone.axis.data(), true)) return e;
    const std::optional<RotationOrder> order =
        tokens.size() == 5 ? parse_acclaim_order(tokens[4]) : std::nullopt;
    if (!order) return error("expected 'axis ax ay az ORDER' with ORDER such as XYZ");
    bone.axis_order = *order;
    return std::nullopt;
  }
  if (key == "dof") {
    bone.dofs.clear();
    for (std::size_t i = 1; i < tokens.size(); ++i) {
      const std::optional<Dof> dof = parse_dof(tokens[i]);
      if (!dof)
        return error("expected rx, ry, rz, tx, ty, tz or l in 'dof', got " +
                     quote_token(tokens[i]));
      if (std::find(bone.dofs.begin(), bone.dofs.end(), *dof) != bone.dofs.end())
        return error("dof " + quote_token(tokens[i]) + " appears twice");
      bone.dofs.push_back(*dof);
    }
    return std::nullopt;
  }
  if (key == "limits") return limits(tokens);
  if (key == "bodymass" || key == "cofmass") {  // Vicon extras, not needed here
    double v = 0.0;
    return numbers(tokens, 1, 1, &v);
  }
  return error("unknown bone entry " + quote_token(tokens[0]) +
               " (expected id, name, direction, length, axis, dof, limits or end)");
}

std::optional<Error> AsfParser::finish_bone() {
  in_block_ = false;
  AsfBone& bone = data_.bones.back();
  const std::string where = " in the bone block begun on line " + std::to_string(bone.line);
  if (bone.name.empty()) return error("no 'name'" + where);
  if (!bone.has_direction) return error("no 'direction' for bone '" + bone.name + "'");
  if (!bone.has_length) return error("no 'length' for bone '" + bone.name + "'");
  const int index = static_cast<int>(data_.bones.size()) - 1;
  if (!data_.index.emplace(bone.name, index).second)
    return error("bone name " + quote_token(bone.name) + " is used twice" + where);
  return std::nullopt;
}

std::optional<Error> AsfParser::hierarchy_line(const std::vector<std::string_view>& tokens) {
  if (hierarchy_done_)
    return error("expected a ':' keyword after the hierarchy's 'end', got " +
                 quote_token(tokens[0]));
  if (!in_block_) {
    if (!iequals(tokens[0], "begin") || tokens.size() != 1)
      return error("expected 'begin' after ':hierarchy', got " + quote_token(tokens[0]));
    in_block_ = true;
    block_line_ = lines_.line();
    return std::nullopt;
  }
  if (iequals(tokens[0], "end") && tokens.size() == 1) {
    in_block_ = false;
    hierarchy_done_ = true;
    return std::nullopt;
  }
  const auto parent = data_.index.find(tokens[0]);
  if (parent == data_.index.end())
    return error("hierarchy names unknown bone " + quote_token(tokens[0]));
  if (tokens.size() < 2)
    return error("hierarchy line lists no children of " + quote_token(tokens[0]));
  for (std::size_t i = 1; i < tokens.size(); ++i) {
    const auto child = data_.index.find(tokens[i]);
    if (child == data_.index.end())
      return error("hierarchy names unknown bone " + quote_token(tokens[i]));
    AsfBone& c = data_.bones[static_cast<std::size_t>(child->second)];
    if (child->second == 0) return error("the root cannot be a child");
    if (c.parent >= 0)
      return error("bone '" + c.name + "' already has parent '" +
                   data_.bones[static_cast<std::size_t>(c.parent)].name + "' (line " +
                   std::to_string(c.parent_line) + ")");
    c.parent = parent->second;
    c.parent_line = lines_.line();
    data_.bones[static_cast<std::size_t>(parent->second)].children.push_back(child->second);
  }
  return std::nullopt;
}

Result<AsfData> AsfParser::parse() {
  AsfBone root;
  root.name = "root";
  root.dofs = {Dof::kTx, Dof::kTy, Dof::kTz, Dof::kRx, Dof::kRy, Dof::kRz};
  data_.bones.push_back(std::move(root));
  data_.index.emplace("root", 0);

  while (const std::vector<std::string_view>* tokens = lines_.next()) {
    const std::string_view first = tokens->front();
    if (first.front() == ':') {
      if (auto e = keyword(*tokens)) return *e;
      continue;
    }
    std::optional<Error> e;
    switch (section_) {
      case Section::kNone:
        e = error("expected an ASF ':' keyword, got " + quote_token(first) +
                  " (is this an ASF file?)");
        break;
      case Section::kHeader:
        e = error("unexpected " + quote_token(first) + " (expected a ':' keyword)");
        break;
      case Section::kUnits:
        e = units_line(*tokens);
        break;
      case Section::kSkipped:
        break;
      case Section::kRoot:
        e = root_line(*tokens);
        break;
      case Section::kBonedata:
        e = bone_line(*tokens);
        break;
      case Section::kHierarchy:
        e = hierarchy_line(*tokens);
        break;
    }
    if (e) return *e;
  }
  if (in_block_)
    return error(std::string("file ends inside the ") +
                 (section_ == Section::kHierarchy ? "hierarchy" : "bone block") +
                 " begun on line " + std::to_string(block_line_) + " (missing 'end')");
  if (!seen_root_) return error("no ':root' section (truncated file, or not an ASF?)");
  if (data_.bones.size() > 1 && !hierarchy_done_)
    return error("no complete ':hierarchy' section (truncated file?)");
  if (auto e = connect()) return *e;
  return std::move(data_);
}

// Every bone must hang from the root.
std::optional<Error> AsfParser::connect() {
  const std::size_t n = data_.bones.size();
  std::vector<bool> reached(n, false);
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    reached[static_cast<std::size_t>(b)] = true;
    for (int c : data_.bones[static_cast<std::size_t>(b)].children) stack.push_back(c);
  }
  for (std::size_t b = 1; b < n; ++b) {
    if (reached[b]) continue;
    // Walk up: the chain ends at a bone without a parent, or goes round a
    // cycle (each bone has one parent).
    std::vector<bool> seen(n, false);
    std::size_t at = b;
    while (!seen[at] && data_.bones[at].parent >= 0) {
      seen[at] = true;
      at = static_cast<std::size_t>(data_.bones[at].parent);
    }
    const AsfBone& top = data_.bones[at];
    if (top.parent < 0)
      return error_at(top.line,
                      "bone '" + top.name + "' is not connected to the root in ':hierarchy'");
    return error_at(top.parent_line, "hierarchy has a cycle through bone '" + top.name +
                                         "'; it is not connected to the root");
  }
  return std::nullopt;
}

// The skeleton and per-bone constants derived from an ASF.
struct Rig {
  Skeleton skeleton;
  std::vector<int> bone_of_joint;
  std::vector<QuatD> axis;       // C per joint
  std::vector<QuatD> axis_inv;   // C^-1 per joint
  std::vector<int> value_start;  // first AMC value of each bone (by bone index)
  int value_count = 0;
};

Rig build_rig(const AsfData& asf) {
  Rig rig;
  const std::size_t n = asf.bones.size();
  std::vector<int> joint_of_bone(n, -1);
  // Depth first, children in the order the hierarchy lists them.
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    joint_of_bone[static_cast<std::size_t>(b)] = static_cast<int>(rig.bone_of_joint.size());
    rig.bone_of_joint.push_back(b);
    const std::vector<int>& children = asf.bones[static_cast<std::size_t>(b)].children;
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
  }
  const double to_deg = asf.angles_in_degrees ? 1.0 : 180.0 / std::numbers::pi;
  Skeleton& s = rig.skeleton;
  for (int b : rig.bone_of_joint) {
    const AsfBone& bone = asf.bones[static_cast<std::size_t>(b)];
    s.names.push_back(bone.name);
    Vec3 offset = to_vec3(asf.root_position);
    int parent = -1;
    if (b != 0) {
      const AsfBone& p = asf.bones[static_cast<std::size_t>(bone.parent)];
      parent = joint_of_bone[static_cast<std::size_t>(bone.parent)];
      offset = bone.parent == 0 ? Vec3{}
                                : normalize(to_vec3(p.direction)) * static_cast<float>(p.length);
    }
    s.parents.push_back(parent);
    s.offsets.push_back(offset);
    s.rotation_orders.push_back(RotationOrder::kZYX);
    const bool moves = std::any_of(bone.dofs.begin(), bone.dofs.end(), [](Dof d) {
      return d == Dof::kTx || d == Dof::kTy || d == Dof::kTz;
    });
    s.has_position_channels.push_back(b == 0 || moves);
    const Vec3 axis_deg = to_vec3(bone.axis) * static_cast<float>(to_deg);
    const QuatD c = to_double(euler_to_quat(axis_deg, bone.axis_order));
    rig.axis.push_back(c);
    rig.axis_inv.push_back({c.w, -c.x, -c.y, -c.z});
    if (b != 0 && bone.children.empty()) {
      s.end_sites.push_back({static_cast<int>(s.names.size()) - 1,
                             normalize(to_vec3(bone.direction)) * static_cast<float>(bone.length)});
    }
  }
  for (const AsfBone& bone : asf.bones) {
    rig.value_start.push_back(rig.value_count);
    rig.value_count += static_cast<int>(bone.dofs.size());
  }
  return rig;
}

class AmcParser {
 public:
  AmcParser(std::string_view text, const std::string& name, const AsfData& asf, const Rig& rig,
            Motion& motion)
      : text_size_(text.size()), lines_(text), name_(name), asf_(asf), rig_(rig), motion_(motion) {}

  std::optional<Error> parse();

 private:
  Error error(const std::string& message) const { return Error{name_, lines_.line(), message}; }
  std::optional<Error> bone_line(const std::vector<std::string_view>& tokens);
  std::optional<Error> emit_frame();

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

std::optional<Error> AmcParser::bone_line(const std::vector<std::string_view>& tokens) {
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
  return std::nullopt;
}

std::optional<Error> AmcParser::emit_frame() {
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
  return std::nullopt;
}

std::optional<Error> AmcParser::parse() {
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
        if (auto e = emit_frame()) return e;
      }
      in_frame_ = true;
      frame_number_ = number;
      continue;
    }
    if (parse_int(first, number))
      return error("expected a frame number alone on its line, found extra " +
                   quote_token((*tokens)[1]));
    if (auto e = bone_line(*tokens)) return e;
  }
  if (!in_frame_) return error("no frames in the AMC file (expected a frame number line)");
  return emit_frame();
}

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
  AsfParser asf_parser(asf_text, asf_name);
  Result<AsfData> asf = asf_parser.parse();
  if (!asf) return asf.error();
  const Rig rig = build_rig(*asf);
  if (const std::string problem = validate_skeleton(rig.skeleton); !problem.empty())
    return Error{asf_name, 0, "invalid skeleton: " + problem};

  AsfAmcClip clip;
  clip.length_unit_m = 0.0254 / asf->length_unit;
  Motion& motion = clip.motion;
  motion.skeleton = rig.skeleton;
  motion.source = amc_name;
  const double fps = options.fps > 0.0 ? options.fps : fps_from_name(amc_name);
  motion.frame_time = 1.0 / fps;
  AmcParser amc_parser(amc_text, amc_name, *asf, rig, motion);
  if (auto e = amc_parser.parse()) return *e;
  if (const std::string problem = validate_motion(motion); !problem.empty())
    return Error{amc_name, 0, "invalid motion: " + problem};
  return clip;
}

Result<AsfSkeleton> read_asf_skeleton(const std::string& asf_path) {
  Result<std::string> asf_text = detail::read_text_file(asf_path, kMaxAsfBytes);
  if (!asf_text) return asf_text.error();
  AsfParser asf_parser(*asf_text, asf_path);
  Result<AsfData> asf = asf_parser.parse();
  if (!asf) return asf.error();
  AsfSkeleton out;
  out.skeleton = build_rig(*asf).skeleton;
  if (const std::string problem = validate_skeleton(out.skeleton); !problem.empty())
    return Error{asf_path, 0, "invalid skeleton: " + problem};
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
