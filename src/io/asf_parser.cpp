#include "asf_parser.h"

#include <algorithm>
#include <numbers>
#include <optional>
#include <utility>

namespace fg::acclaim {

namespace {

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
  Status numbers(const std::vector<std::string_view>& tokens, std::size_t first, std::size_t count,
                 double* out, bool extra_allowed = false) const;
  Status keyword(const std::vector<std::string_view>& tokens);
  Status units_line(const std::vector<std::string_view>& tokens);
  Status root_line(const std::vector<std::string_view>& tokens);
  Status bone_line(const std::vector<std::string_view>& tokens);
  Status limits(const std::vector<std::string_view>& tokens);
  Status finish_bone();
  Status hierarchy_line(const std::vector<std::string_view>& tokens);
  Status connect();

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

Status AsfParser::numbers(const std::vector<std::string_view>& tokens, std::size_t first,
                          std::size_t count, double* out, bool extra_allowed) const {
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
  return Ok{};
}

Status AsfParser::keyword(const std::vector<std::string_view>& tokens) {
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
    return Ok{};  // free text may follow on the same line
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
  return Ok{};
}

Status AsfParser::units_line(const std::vector<std::string_view>& tokens) {
  const std::string key = lower(tokens[0]);
  if (key == "mass") {
    double v = 0.0;
    return numbers(tokens, 1, 1, &v);
  }
  if (key == "length") {
    double v = 0.0;
    if (auto e = numbers(tokens, 1, 1, &v); !e) return e;
    if (!(v > 0.0)) return error("':units length' must be positive, got " + quote_token(tokens[1]));
    data_.length_unit = v;
    return Ok{};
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
    return Ok{};
  }
  return error("unknown entry " + quote_token(tokens[0]) +
               " in ':units' (expected mass, length or angle)");
}

Status AsfParser::root_line(const std::vector<std::string_view>& tokens) {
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
    return Ok{};
  }
  if (key == "axis") {
    const std::optional<RotationOrder> order =
        tokens.size() == 2 ? parse_acclaim_order(tokens[1]) : std::nullopt;
    if (!order) return error("expected a rotation order such as 'XYZ' after the root's 'axis'");
    root.axis_order = *order;
    return Ok{};
  }
  if (key == "position") return numbers(tokens, 1, 3, data_.root_position.data());
  if (key == "orientation") return numbers(tokens, 1, 3, root.axis.data());
  return error("unknown entry " + quote_token(tokens[0]) +
               " in ':root' (expected order, axis, position or orientation)");
}

Status AsfParser::limits(const std::vector<std::string_view>& first_line) {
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
  return Ok{};
}

Status AsfParser::bone_line(const std::vector<std::string_view>& tokens) {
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
      return Ok{};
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
    return Ok{};
  }
  if (key == "name") {
    if (tokens.size() != 2) return error("expected one bone name after 'name'");
    bone.name = std::string(tokens[1]);
    return Ok{};
  }
  if (key == "direction") {
    bone.has_direction = true;
    return numbers(tokens, 1, 3, bone.direction.data());
  }
  if (key == "length") {
    bone.has_length = true;
    if (auto e = numbers(tokens, 1, 1, &bone.length); !e) return e;
    if (bone.length < 0.0) return error("bone length is negative: " + quote_token(tokens[1]));
    return Ok{};
  }
  if (key == "axis") {
    if (auto e = numbers(tokens, 1, 3, bone.axis.data(), true); !e) return e;
    const std::optional<RotationOrder> order =
        tokens.size() == 5 ? parse_acclaim_order(tokens[4]) : std::nullopt;
    if (!order) return error("expected 'axis ax ay az ORDER' with ORDER such as XYZ");
    bone.axis_order = *order;
    return Ok{};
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
    return Ok{};
  }
  if (key == "limits") return limits(tokens);
  if (key == "bodymass" || key == "cofmass") {  // Vicon extras, not needed here
    double v = 0.0;
    return numbers(tokens, 1, 1, &v);
  }
  return error("unknown bone entry " + quote_token(tokens[0]) +
               " (expected id, name, direction, length, axis, dof, limits or end)");
}

Status AsfParser::finish_bone() {
  in_block_ = false;
  AsfBone& bone = data_.bones.back();
  const std::string where = " in the bone block begun on line " + std::to_string(bone.line);
  if (bone.name.empty()) return error("no 'name'" + where);
  if (!bone.has_direction) return error("no 'direction' for bone '" + bone.name + "'");
  if (!bone.has_length) return error("no 'length' for bone '" + bone.name + "'");
  const int index = static_cast<int>(data_.bones.size()) - 1;
  if (!data_.index.emplace(bone.name, index).second)
    return error("bone name " + quote_token(bone.name) + " is used twice" + where);
  return Ok{};
}

Status AsfParser::hierarchy_line(const std::vector<std::string_view>& tokens) {
  if (hierarchy_done_)
    return error("expected a ':' keyword after the hierarchy's 'end', got " +
                 quote_token(tokens[0]));
  if (!in_block_) {
    if (!iequals(tokens[0], "begin") || tokens.size() != 1)
      return error("expected 'begin' after ':hierarchy', got " + quote_token(tokens[0]));
    in_block_ = true;
    block_line_ = lines_.line();
    return Ok{};
  }
  if (iequals(tokens[0], "end") && tokens.size() == 1) {
    in_block_ = false;
    hierarchy_done_ = true;
    return Ok{};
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
  return Ok{};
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
      if (auto e = keyword(*tokens); !e) return e.error();
      continue;
    }
    Status e = Ok{};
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
    if (!e) return e.error();
  }
  if (in_block_)
    return error(std::string("file ends inside the ") +
                 (section_ == Section::kHierarchy ? "hierarchy" : "bone block") +
                 " begun on line " + std::to_string(block_line_) + " (missing 'end')");
  if (!seen_root_) return error("no ':root' section (truncated file, or not an ASF?)");
  if (data_.bones.size() > 1 && !hierarchy_done_)
    return error("no complete ':hierarchy' section (truncated file?)");
  if (auto e = connect(); !e) return e.error();
  return std::move(data_);
}

// Every bone must hang from the root.
Status AsfParser::connect() {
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
  return Ok{};
}
}  // namespace

Result<AsfData> parse_asf(std::string_view text, const std::string& name) {
  AsfParser parser(text, name);
  return parser.parse();
}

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

}  // namespace fg::acclaim
