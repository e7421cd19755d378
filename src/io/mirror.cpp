#include "fatgraph/io/mirror.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>

#include "fatgraph/core/body_root.h"
#include "fatgraph/core/forward_kinematics.h"

namespace fg {
namespace {

constexpr std::string_view kSides[][2] = {{"Left", "Right"}, {"left", "right"}, {"LEFT", "RIGHT"}};

char other_side(char c) {
  switch (c) {
    case 'L':
      return 'R';
    case 'R':
      return 'L';
    case 'l':
      return 'r';
    case 'r':
      return 'l';
    default:
      return '\0';
  }
}

// The names `name` would have on the other side, by each rule of mirror.h.
std::vector<std::string> other_side_names(const std::string& name) {
  std::vector<std::string> out;
  for (const auto& pair : kSides)
    for (int side = 0; side < 2; ++side)
      if (const std::size_t at = name.find(pair[side]); at != std::string::npos) {
        std::string other = name;
        other.replace(at, pair[side].size(), pair[1 - side]);
        out.push_back(std::move(other));
      }
  if (name.size() >= 2) {
    if (const char c = other_side(name.front())) {
      std::string other = name;
      other.front() = c;
      out.push_back(std::move(other));
    }
    const char before = name[name.size() - 2];
    if (const char c = other_side(name.back()); c && (before == '_' || before == '.')) {
      std::string other = name;
      other.back() = c;
      out.push_back(std::move(other));
    }
  }
  return out;
}

// Whether the name says a side by the "Left"/"Right" words (the letter
// rules name too much: "lowerback", "RL_BoneRoot").
int side_by_word(const std::string& name) {
  for (const auto& pair : kSides) {
    if (name.find(pair[0]) != std::string::npos) return 1;
    if (name.find(pair[1]) != std::string::npos) return 2;
  }
  return 0;
}

std::optional<int> partner_by_name(const Skeleton& s, int j) {
  const std::string& name = s.names[static_cast<std::size_t>(j)];
  for (const std::string& other : other_side_names(name))
    if (const std::optional<int> k = s.find(other); k && *k != j) {
      // Only mutual pairs: "LeftHand" -> "RightHand" -> "LeftHand".
      for (const std::string& back : other_side_names(other))
        if (back == name) return k;
    }
  return std::nullopt;
}

Vec3 reflect(Vec3 v, Vec3 n) { return v - n * (2.0f * dot(v, n)); }

// R Q R for a rotation Q and the reflection R with unit normal n: the same
// angle about the reflected axis, negated (an axis is an axial vector).
Quat reflect(Quat q, Vec3 n) {
  const Vec3 axis = reflect(Vec3{q.x, q.y, q.z}, n) * -1.0f;
  return {q.w, axis.x, axis.y, axis.z};
}

// The turns whose products with any quaternion are exact in floating point:
// the identity and the half turns about the axes, each component 0 or +-1.
// With every B_j one of them, mirroring changes signs and swaps components
// and nothing else, so mirroring twice gives the clip back bit for bit.
constexpr Quat kExactTurns[] = {{1.0f, 0.0f, 0.0f, 0.0f},
                                {0.0f, 1.0f, 0.0f, 0.0f},
                                {0.0f, 0.0f, 1.0f, 0.0f},
                                {0.0f, 0.0f, 0.0f, 1.0f}};

bool is_exact_turn(Quat q) {
  for (const Quat& e : kExactTurns)
    if ((q.w == e.w && q.x == e.x && q.y == e.y && q.z == e.z) ||
        (q.w == -e.w && q.x == -e.x && q.y == -e.y && q.z == -e.z))
      return true;
  return false;
}

// The partner's turn for a joint's turn B (mirror.h): R B^-1 R, with R the
// reflection through x = 0. Mirroring twice then gives W R B_p R B_j = W:
// the original.
Quat partner_turn(Quat b) { return reflect(conjugate(b), Vec3{1.0f, 0.0f, 0.0f}); }

// A turn that is its own partner's, nearest B (the midpoint of B and its
// partner's turn; the map is an involution, so the midpoint is fixed by it):
// what a joint on the plane needs.
Quat own_partner_turn(Quat b) {
  const Quat p = partner_turn(b);
  if (p.w == b.w && p.x == b.x && p.y == b.y && p.z == b.z) return b;  // keeps exact turns exact
  return normalize(slerp(b, p, 0.5f));
}

// The exact turn (kExactTurns, either sign) nearest `b`; for a joint on the
// plane only those that are their own partner's (not the half turn about X,
// which no bone on the plane can need).
Quat nearest_exact_turn(Quat b, bool on_plane) {
  Quat best = quat_identity();
  float best_dot = -1.0f;
  for (const Quat& e : kExactTurns) {
    if (on_plane && e.x != 0.0f) continue;
    const float d = dot(b, e);
    if (std::fabs(d) > best_dot) {
      best_dot = std::fabs(d);
      best = d < 0.0f ? -e : e;
    }
  }
  return best;
}

Quat about(Vec3 unit_axis, float angle) {
  const float s = std::sin(0.5f * angle);
  return {std::cos(0.5f * angle), unit_axis.x * s, unit_axis.y * s, unit_axis.z * s};
}

// The smallest rotation taking direction a onto direction b.
Quat between(Vec3 a, Vec3 b) {
  a = normalize(a);
  b = normalize(b);
  const Vec3 axis = cross(a, b);
  const float s = length(axis);
  const float c = std::clamp(dot(a, b), -1.0f, 1.0f);
  if (s > 1e-6f) return about(axis / s, std::atan2(s, c));
  if (c > 0.0f) return quat_identity();
  // Opposite: half a turn about any axis across a.
  Vec3 across = cross(a, std::fabs(a.x) < 0.9f ? Vec3{1.0f, 0.0f, 0.0f} : Vec3{0.0f, 1.0f, 0.0f});
  return about(normalize(across), 3.14159265f);
}

// The rotation that takes `from[i]` onto `to[i]`: exactly for the longest
// pair, and about that direction as near as can be for the next one not
// parallel to it (TRIAD); the identity when there is nothing to take.
// `free_axis`: the longest `from` when no second one fixed the turn about
// it (a joint with one bone below it), else zero.
Quat turn_onto(const std::vector<Vec3>& from, const std::vector<Vec3>& to, Vec3& free_axis) {
  free_axis = Vec3{};
  if (from.empty()) return quat_identity();
  std::size_t first = 0;
  for (std::size_t i = 1; i < from.size(); ++i)
    if (length(from[i]) > length(from[first])) first = i;
  if (!(length(from[first]) > 1e-9f)) return quat_identity();
  Quat q = between(from[first], to[first]);
  const Vec3 axis = normalize(to[first]);
  for (std::size_t i = 0; i < from.size(); ++i) {
    if (i == first) continue;
    const Vec3 a = rotate(q, from[i]), b = to[i];
    const Vec3 pa = a - axis * dot(a, axis), pb = b - axis * dot(b, axis);
    if (length(pa) < 0.05f * length(a) || length(pb) < 0.05f * length(b)) continue;
    const float angle = std::atan2(dot(cross(pa, pb), axis), dot(pa, pb));
    return normalize(about(axis, angle) * q);
  }
  free_axis = normalize(from[first]);
  return q;
}

bool is_identity(Quat q) { return std::fabs(q.w) > 1.0f - 1e-6f; }

}  // namespace

Result<MirrorPairs> find_mirror_pairs(const Skeleton& s, const std::string& file,
                                      const JointMap& names) {
  if (names.entries.empty()) return find_mirror_pairs(s, file);
  Skeleton renamed = s;
  for (std::string& n : renamed.names) n = std::string(names.rename(n));
  if (Status st = validate_skeleton(renamed); !st)
    return Error{file, 0, "cannot mirror: after the joint map, " + st.error().message,
                 ErrorCode::kInvalidInput, "joint_map"};
  return find_mirror_pairs(renamed, file);
}

Result<MirrorPairs> find_mirror_pairs(const Skeleton& s, const std::string& file) {
  if (Status st = validate_skeleton(s); !st) return st.error();
  const int joints = s.joint_count();
  const double tolerance = kMirrorTolerance * std::max(skeleton_size(s), 1e-6);
  const double exact_tolerance = kMirrorExactTolerance * std::max(skeleton_size(s), 1e-6);
  auto name = [&](int j) { return "'" + s.names[static_cast<std::size_t>(j)] + "'"; };
  auto fail = [&](std::string message) -> Result<MirrorPairs> {
    return Error{file, 0, "cannot mirror: " + std::move(message), ErrorCode::kInvalidInput,
                 "skeleton"};
  };
  auto parent = [&](int j) { return s.parents[static_cast<std::size_t>(j)]; };
  auto bone = [&](int j) { return double(length(s.offsets[static_cast<std::size_t>(j)])); };

  MirrorPairs out;
  std::vector<int>& partner = out.partner;
  partner.assign(static_cast<std::size_t>(joints), -1);
  for (int j = 0; j < joints; ++j)
    if (const std::optional<int> k = partner_by_name(s, j))
      partner[static_cast<std::size_t>(j)] = *k;
  // A side's name without the other side's: by structure (parents come
  // before children, so the parent's partner is known).
  for (int j = 1; j < joints; ++j) {
    const int side = side_by_word(s.names[static_cast<std::size_t>(j)]);
    if (partner[static_cast<std::size_t>(j)] >= 0 || side == 0) continue;
    const int p = parent(j);
    const int p_partner =
        partner[static_cast<std::size_t>(p)] >= 0 ? partner[static_cast<std::size_t>(p)] : p;
    int best = -1;
    double best_difference = tolerance;
    for (int k = 1; k < joints; ++k) {
      if (k == j || partner[static_cast<std::size_t>(k)] >= 0 || parent(k) != p_partner ||
          side_by_word(s.names[static_cast<std::size_t>(k)]) != 3 - side)
        continue;
      const double d = std::fabs(bone(k) - bone(j));
      if (d <= best_difference) {
        best_difference = d;
        best = k;
      }
    }
    if (best >= 0) {
      partner[static_cast<std::size_t>(j)] = best;
      partner[static_cast<std::size_t>(best)] = j;
    }
  }
  for (int j = 0; j < joints; ++j) {
    int& k = partner[static_cast<std::size_t>(j)];
    if (k < 0) k = j;
    if (k > j) ++out.pairs;
  }
  // The hips: the pair nearest the root whose joints stand apart at rest
  // (CMU's LHipJoint and RHipJoint sit on the root: their children).
  std::vector<Vec3> rest(static_cast<std::size_t>(joints));
  std::vector<int> depth(static_cast<std::size_t>(joints), 0);
  for (int j = 0; j < joints; ++j) {
    const auto i = static_cast<std::size_t>(j);
    rest[i] =
        parent(j) < 0 ? s.offsets[i] : rest[static_cast<std::size_t>(parent(j))] + s.offsets[i];
    depth[i] = parent(j) < 0 ? 0 : depth[static_cast<std::size_t>(parent(j))] + 1;
  }
  for (int j = 1; j < joints; ++j) {
    const int k = partner[static_cast<std::size_t>(j)];
    if (k <= j ||
        length(rest[static_cast<std::size_t>(j)] - rest[static_cast<std::size_t>(k)]) <= tolerance)
      continue;
    if (out.left_hip >= 0 &&
        depth[static_cast<std::size_t>(j)] >= depth[static_cast<std::size_t>(out.left_hip)])
      continue;
    const std::string& named = s.names[static_cast<std::size_t>(j)];
    const bool right = side_by_word(named) == 2 ||
                       (side_by_word(named) == 0 && (named.front() == 'R' || named.front() == 'r'));
    out.left_hip = right ? k : j;
    out.right_hip = partner[static_cast<std::size_t>(out.left_hip)];
  }
  if (out.left_hip < 0)
    return fail(
        "no left/right pair of joints apart from each other (names with Left/Right, or L/R as "
        "their first or last letter)");

  // Structure: partners hang from partners and their bones are as long.
  for (int j = 0; j < joints; ++j) {
    const int k = partner[static_cast<std::size_t>(j)];
    const int pj = parent(j), pk = parent(k);
    if ((pj < 0) != (pk < 0) || (pj >= 0 && pk != partner[static_cast<std::size_t>(pj)]))
      return fail("joints " + name(j) + " and " + name(k) +
                  " are partners but their parents are not");
    if (j != 0 && std::fabs(bone(j) - bone(k)) > tolerance)
      return fail("the bones of " + name(j) + " and " + name(k) + " differ by " +
                  std::to_string(std::fabs(bone(j) - bone(k))) + " units (at most " +
                  std::to_string(tolerance) + ")");
  }

  // B_j: j's child offsets onto the reflections of its partner's through
  // the plane x = 0 (mirror_motion's plane, moved along x: B is the same).
  const Vec3 n{1.0f, 0.0f, 0.0f};
  out.turn.assign(static_cast<std::size_t>(joints), quat_identity());
  out.twist_axis.assign(static_cast<std::size_t>(joints), Vec3{});
  std::vector<std::vector<int>> child_joints(static_cast<std::size_t>(joints));
  for (int c = 1; c < joints; ++c) {
    child_joints[static_cast<std::size_t>(parent(c))].push_back(c);
  }
  std::vector<Quat> exact_turn(static_cast<std::size_t>(joints));
  bool all_exact = true;
  for (int j = 0; j < joints; ++j) {
    const int k = partner[static_cast<std::size_t>(j)];
    std::vector<Vec3> from, to;
    for (int c : child_joints[static_cast<std::size_t>(j)]) {
      from.push_back(s.offsets[static_cast<std::size_t>(c)]);
      to.push_back(
          reflect(s.offsets[static_cast<std::size_t>(partner[static_cast<std::size_t>(c)])], n));
    }
    // End sites in the order they hang: the k-th of j against the k-th of its partner.
    std::vector<Vec3> sites_j, sites_k;
    for (const EndSite& e : s.end_sites) {
      if (e.joint == j) sites_j.push_back(e.offset);
      if (e.joint == k) sites_k.push_back(e.offset);
    }
    if (sites_j.size() == sites_k.size())
      for (std::size_t i = 0; i < sites_j.size(); ++i) {
        from.push_back(sites_j[i]);
        to.push_back(reflect(sites_k[i], n));
      }
    Vec3 free_axis;
    Quat b = turn_onto(from, to, free_axis);
    for (std::size_t i = 0; i < from.size(); ++i)
      if (const double off = length(rotate(b, from[i]) - to[i]); off > tolerance)
        return fail("the bones below " + name(j) + " are not the mirror image of those below " +
                    name(k) + " (" + std::to_string(off) + " units apart; at most " +
                    std::to_string(tolerance) + ")");
    out.turn[static_cast<std::size_t>(j)] = b;
    // Only where the two sides' rest axes differ is the turn about a lone
    // bone a guess; on a rig symmetric at rest the identity is the answer.
    out.twist_axis[static_cast<std::size_t>(j)] = is_identity(b) ? Vec3{} : free_axis;
    exact_turn[static_cast<std::size_t>(j)] = nearest_exact_turn(b, k == j);
    for (std::size_t i = 0; i < from.size(); ++i)
      all_exact = all_exact && length(rotate(exact_turn[static_cast<std::size_t>(j)], from[i]) -
                                      to[i]) <= exact_tolerance;
  }
  // A rig symmetric at rest but for the capture's millimetres (CMU's, SNU's
  // tennis player's) takes the exact turns: mirrored local rotations are
  // then the partner's with signs changed, which is what a mirrored pose
  // means on such a rig, and mirroring twice is exact. Its bones then miss
  // their partners' reflections by the rig's own asymmetry, within
  // kMirrorExactTolerance. A rig with one joint beyond that keeps every
  // fitted turn: SNU's walks and kicks, whose sides have their own rest axes
  // (their feet would miss by 4%), and HDM05's (clavicles 0.8%, neck 0.9%).
  if (all_exact) {
    out.turn = exact_turn;
    for (std::size_t j = 0; j < out.turn.size(); ++j)
      if (is_identity(out.turn[j])) out.twist_axis[j] = Vec3{};
  }
  // One turn per pair, the other its partner's (the two sides' bones differ
  // a little, so two fits would not undo each other).
  for (int j = 0; j < joints; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const int k = partner[i];
    if (k == j) {
      out.turn[i] = own_partner_turn(out.turn[i]);
    } else if (k > j) {
      out.turn[static_cast<std::size_t>(k)] = partner_turn(out.turn[i]);
      out.twist_axis[static_cast<std::size_t>(k)] = Vec3{};
    }
  }
  out.exact = std::all_of(out.turn.begin(), out.turn.end(), is_exact_turn) &&
              std::all_of(out.twist_axis.begin(), out.twist_axis.end(),
                          [](Vec3 v) { return length(v) == 0.0f; });
  return out;
}

namespace {

// The turn about `d` (unit, in B0's target frame) that makes the mirrored
// joint's local rotations A_f about(d, t) B0 nearest the original joint's
// q_f over the clip, to the nearest quarter turn: the rig's convention for
// the lone bone's roll, which the bones' positions cannot show. With
// Z_f = A_f^-1 q_f B0^-1 the match of about(d, t) is
// |cos(t/2) Z_f.w + sin(t/2) d . Z_f.v|, best at t/2 = atan2(sum b, sum a)
// once each (a, b) = (Z_f.w, d . Z_f.v) is turned to agree with the sum
// (q and -q are one rotation).
float lone_bone_roll(const std::vector<Quat>& a_f, const std::vector<Quat>& q_f, Quat b0, Vec3 d) {
  double sa = 0.0, sb = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    double na = 0.0, nb = 0.0;
    for (std::size_t f = 0; f < a_f.size(); ++f) {
      const Quat z = conjugate(a_f[f]) * q_f[f] * conjugate(b0);
      double al = z.w, be = dot(d, Vec3{z.x, z.y, z.z});
      const bool flip = pass == 0 ? (na * al + nb * be < 0.0) : (sa * al + sb * be < 0.0);
      if (flip) {
        al = -al;
        be = -be;
      }
      na += al;
      nb += be;
    }
    sa = na;
    sb = nb;
  }
  const double t = 2.0 * std::atan2(sb, sa);
  const double quarter = 0.5 * 3.14159265358979;
  return static_cast<float>(std::round(t / quarter) * quarter);
}

}  // namespace

Motion mirror_motion(const Motion& motion, const MirrorPairs& pairs) {
  Motion out = motion;
  out.source = motion.source + "~m";
  const int joints = motion.joint_count();
  const auto J = static_cast<std::size_t>(joints);
  const auto F = static_cast<std::size_t>(std::max(motion.frame_count, 0));
  if (F == 0) return out;
  // Joint j's mirrored world rotation is R W_k R B_j (k its partner, R the
  // reflection through x = 0, mirror.h). Its local rotation is then
  // B_p^-1 (R q_k R) B_j with p its parent, and R q R = (w, x, -y, -z): the
  // partner's local rotation with two signs changed, turned by fixed
  // quaternions. Working on local rotations, not world transforms, keeps
  // every step exact when the turns are (MirrorPairs::exact). Parents come
  // first: a lone bone's roll is fitted against its parent's turn.
  auto mirror_rotation = [](Quat q) { return Quat{q.w, q.x, -q.y, -q.z}; };
  auto mirror_point = [](Vec3 v) { return Vec3{-v.x, v.y, v.z}; };
  std::vector<Quat> relative(F), original(F), turns(J);
  for (std::size_t j = 0; j < J; ++j) {
    const auto k = static_cast<std::size_t>(pairs.partner[j]);
    const int p = motion.skeleton.parents[j];
    const Quat parent_undo =
        p < 0 ? quat_identity() : conjugate(turns[static_cast<std::size_t>(p)]);
    for (std::size_t f = 0; f < F; ++f) {
      const Quat reflected = mirror_rotation(motion.frame_rotations(static_cast<int>(f))[k]);
      relative[f] = p < 0 ? reflected : parent_undo * reflected;
      original[f] = motion.frame_rotations(static_cast<int>(f))[j];
    }
    Quat b = pairs.turn[j];
    const Vec3 lone = pairs.twist_axis[j];
    if (k < j) {
      b = partner_turn(turns[k]);  // the pair's first took the roll
    } else if (length(lone) > 0.5f) {
      const Vec3 d = normalize(rotate(b, lone));
      b = normalize(about(d, lone_bone_roll(relative, original, b, d)) * b);
      if (k == j) b = own_partner_turn(b);
    }
    turns[j] = b;
    const bool moves = motion.skeleton.has_position_channels[j];
    for (std::size_t f = 0; f < F; ++f) {
      out.frame_rotations(static_cast<int>(f))[j] = relative[f] * b;
      if (!moves) continue;
      // The root's position reflected; a lower joint's offset from its
      // parent reflected and taken into the parent's turned frame.
      const Vec3 t = mirror_point(motion.frame_translations(static_cast<int>(f))[k]);
      out.frame_translations(static_cast<int>(f))[j] = p < 0 ? t : rotate(parent_undo, t);
    }
  }
  return out;
}

}  // namespace fg
