#include "fatgraph/io/character_mapping.h"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <unordered_map>

#include "fatgraph/io/asf_amc_reader.h"
#include "fatgraph/core/body_root.h"
#include "fatgraph/core/body_scale.h"
#include "fatgraph/core/transform.h"

namespace fg {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool names_an_ankle(std::string_view name) {
  const std::string n = lower(name);
  return n.find("foot") != std::string::npos || n.find("ankle") != std::string::npos;
}

double offset_length(const Skeleton& s, int j) {
  const Vec3 o = s.offsets[static_cast<std::size_t>(j)];
  return std::sqrt(double(o.x) * o.x + double(o.y) * o.y + double(o.z) * o.z);
}

int parent_of(const Skeleton& s, int j) { return s.parents[static_cast<std::size_t>(j)]; }

bool same(Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
bool same_rotation(Quat a, Quat b) { return a.w == b.w && a.x == b.x && a.y == b.y && a.z == b.z; }
bool is_identity(Quat q) { return same_rotation(q, quat_identity()); }

// In double, as scale_motion() does, so that a scale of 1 changes nothing.
Vec3 scaled(Vec3 v, double s) {
  return {static_cast<float>(v.x * s), static_cast<float>(v.y * s), static_cast<float>(v.z * s)};
}

}  // namespace

Motion from_body_root(const Motion& m, int body) {
  if (body == 0) return m;
  Motion out;
  const Skeleton& s = m.skeleton;
  for (int j = body; j < s.joint_count(); ++j) {
    const auto u = static_cast<std::size_t>(j);
    const int parent = j == body ? -1 : s.parents[u] - body;
    out.skeleton.add_joint(s.names[u], parent, j == body ? Vec3{} : s.offsets[u],
                           s.rotation_orders[u],
                           j == body ? true : static_cast<bool>(s.has_position_channels[u]));
  }
  for (const EndSite& e : s.end_sites)
    if (e.joint >= body) out.skeleton.end_sites.push_back({e.joint - body, e.offset});
  if (!s.rest_rotations.empty()) {
    // The new root rests as the body did in the world, the rest as before.
    out.skeleton.rest_rotations.assign(s.rest_rotations.begin() + body, s.rest_rotations.end());
    out.skeleton.rest_rotations[0] = rest_world_rotations(s)[static_cast<std::size_t>(body)];
  }
  out.frame_time = m.frame_time;
  out.source = m.source;
  out.resize(m.frame_count);
  for (int f = 0; f < m.frame_count; ++f) {
    Transform world{};
    for (int j = 0; j <= body; ++j)  // the chain above the body: parent j - 1
      world = world * Transform{m.frame_rotations(f)[static_cast<std::size_t>(j)],
                                m.frame_translations(f)[static_cast<std::size_t>(j)]};
    auto rot = out.frame_rotations(f);
    auto tr = out.frame_translations(f);
    for (int j = body; j < s.joint_count(); ++j) {
      rot[static_cast<std::size_t>(j - body)] = m.frame_rotations(f)[static_cast<std::size_t>(j)];
      tr[static_cast<std::size_t>(j - body)] = m.frame_translations(f)[static_cast<std::size_t>(j)];
    }
    rot[0] = world.rotation;
    tr[0] = world.translation;
  }
  return out;
}

Skeleton character_skeleton(const Motion& clip) {
  const int body = find_body_root(clip);
  if (body == 0) return clip.skeleton;
  return from_body_root(slice_frames(clip, 0, 1), body).skeleton;
}

Result<Skeleton> import_character_skeleton(const std::string& path, const ImportOptions& options) {
  std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".asf") {
    auto asf = read_asf_skeleton(path);
    if (!asf) return asf.error();
    Motion m;
    m.skeleton = std::move(asf->skeleton);
    scale_motion(m, options.scale.value_or(asf->length_unit_m));
    return std::move(m.skeleton);
  }
  ImportOptions o = options;
  o.fps.reset();  // the skeleton does not depend on the rate
  auto imported = import_motion(path, o);
  if (!imported) return imported.error();
  return character_skeleton(imported->motion);
}

std::vector<int> find_ankles(const Skeleton& s) {
  std::vector<int> ankles;
  for (int j = 0; j < s.joint_count(); ++j) {
    const int p = parent_of(s, j);
    if (p < 0 || parent_of(s, p) < 0) continue;
    if (names_an_ankle(s.names[static_cast<std::size_t>(j)]) &&
        !names_an_ankle(s.names[static_cast<std::size_t>(p)]))
      ankles.push_back(j);
  }
  if (ankles.size() != 2) ankles.clear();
  return ankles;
}

std::vector<int> main_chain_joints(const Skeleton& character) {
  std::vector<bool> in_chain(static_cast<std::size_t>(character.joint_count()), false);
  if (character.joint_count() == 0) return {};
  in_chain[0] = true;
  std::vector<int> ends = find_ankles(character);
  if (const int head = find_head_joint(character); head >= 0) ends.push_back(head);
  for (int j : ends)
    for (; j >= 0; j = parent_of(character, j)) in_chain[static_cast<std::size_t>(j)] = true;
  std::vector<int> out;
  for (int j = 0; j < character.joint_count(); ++j)
    if (in_chain[static_cast<std::size_t>(j)]) out.push_back(j);
  return out;
}

double leg_length(const Skeleton& s) {
  double sum = 0.0;
  for (int ankle : find_ankles(s))
    sum += offset_length(s, ankle) + offset_length(s, parent_of(s, ankle));
  return sum;
}

bool is_on_skeleton(const Motion& motion, const Skeleton& skeleton) {
  const Skeleton& s = motion.skeleton;
  if (s.names != skeleton.names || s.parents != skeleton.parents ||
      s.end_sites.size() != skeleton.end_sites.size())
    return false;
  for (std::size_t j = 0; j < s.offsets.size(); ++j)
    if (!same(s.offsets[j], skeleton.offsets[j])) return false;
  for (std::size_t e = 0; e < s.end_sites.size(); ++e)
    if (s.end_sites[e].joint != skeleton.end_sites[e].joint ||
        !same(s.end_sites[e].offset, skeleton.end_sites[e].offset))
      return false;
  for (int j = 0; j < s.joint_count(); ++j)
    if (!same_rotation(s.rest_rotation(j), skeleton.rest_rotation(j))) return false;
  return true;
}

Result<CharacterMapping> map_onto_character(Motion clip, const Skeleton& character,
                                            const JointMap& names) {
  CharacterMapping out;
  const std::string file = clip.source;
  // On the character skeleton already (which has no scaffolding above its
  // body root): nothing to do, and no pass over the frames.
  if (is_on_skeleton(clip, character)) {
    out.motion = std::move(clip);
    out.report.identical = true;
    return out;
  }
  const int body = find_body_root(clip);
  const Motion m = body == 0 ? std::move(clip) : from_body_root(clip, body);
  const Skeleton& s = m.skeleton;
  const int n = s.joint_count(), k = character.joint_count();
  if (k == 0) return Error{file, 0, "the character skeleton has no joints"};

  // Joints by name (after the map), both ways.
  std::unordered_map<std::string_view, int> by_name;
  for (int i = 0; i < n; ++i) {
    const std::string_view name = names.rename(s.names[static_cast<std::size_t>(i)]);
    if (auto [it, fresh] = by_name.emplace(name, i); !fresh)
      return Error{file, 0,
                   "joints '" + s.names[static_cast<std::size_t>(it->second)] + "' and '" +
                       s.names[static_cast<std::size_t>(i)] + "' both go by the name '" +
                       std::string(name) + "' (after the joint map)"};
  }
  std::vector<int> source(static_cast<std::size_t>(k), -1), target(static_cast<std::size_t>(n), -1);
  for (int j = 0; j < k; ++j)
    if (auto it = by_name.find(character.names[static_cast<std::size_t>(j)]); it != by_name.end()) {
      source[static_cast<std::size_t>(j)] = it->second;
      target[static_cast<std::size_t>(it->second)] = j;
    }
  if (source[0] > 0)
    return Error{file, 0,
                 "its body root is '" + s.names[0] + "' and the character's '" +
                     character.names[0] + "', which is joint '" +
                     s.names[static_cast<std::size_t>(source[0])] +
                     "' here: another skeleton topology"};
  for (int j : main_chain_joints(character))
    if (source[static_cast<std::size_t>(j)] < 0)
      return Error{file, 0,
                   "lacks joint '" + character.names[static_cast<std::size_t>(j)] +
                       "' of the character's main chain (hips, spine to the head, legs to the "
                       "ankles); give other names with a joint map"};

  // Each matched joint must hang below the clip joint of its nearest matched
  // ancestor in the character; the clip joints in between (dropped) pass
  // their rotations on, top first.
  std::vector<std::vector<int>> between(static_cast<std::size_t>(k));
  for (int j = 1; j < k; ++j) {
    const int i = source[static_cast<std::size_t>(j)];
    if (i < 0) continue;
    int a = parent_of(character, j);
    while (source[static_cast<std::size_t>(a)] < 0) a = parent_of(character, a);
    std::vector<int>& chain = between[static_cast<std::size_t>(j)];
    int p = parent_of(s, i);
    for (; p >= 0 && target[static_cast<std::size_t>(p)] < 0; p = parent_of(s, p))
      chain.insert(chain.begin(), p);
    if (p != source[static_cast<std::size_t>(a)])
      return Error{file, 0,
                   "joint '" + s.names[static_cast<std::size_t>(i)] + "' hangs from '" +
                       (p >= 0 ? s.names[static_cast<std::size_t>(p)] : std::string("nothing")) +
                       "' here but from '" + character.names[static_cast<std::size_t>(a)] +
                       "' in the character: another skeleton topology"};
  }
  for (int j = 0; j < k; ++j)
    if (source[static_cast<std::size_t>(j)] < 0)
      out.report.missing.push_back(character.names[static_cast<std::size_t>(j)]);
  for (int i = 0; i < n; ++i)
    if (target[static_cast<std::size_t>(i)] < 0)
      out.report.dropped.push_back(s.names[static_cast<std::size_t>(i)]);

  // Root scale: the legs from the hip (the ankle's grandparent) down, along
  // the clip's own bones between the matched hip and ankle.
  const std::vector<int> ankles = find_ankles(character);
  double clip_legs = 0.0;
  for (int ankle : ankles) {
    const int hip =
        source[static_cast<std::size_t>(parent_of(character, parent_of(character, ankle)))];
    double leg = 0.0;  // summed in leg_length()'s order, so equal bones give exactly 1
    for (int i = source[static_cast<std::size_t>(ankle)]; i >= 0 && i != hip; i = parent_of(s, i))
      leg += offset_length(s, i);
    clip_legs += leg;
  }
  const double character_legs = leg_length(character);
  if (character_legs > 0.0 && clip_legs > 0.0) out.report.root_scale = character_legs / clip_legs;

  // Rotations go across relative to each skeleton's rest pose: a bone turns
  // in the world from its rest as the clip's bone turns from its own. With
  // D = world * rest_world^-1 the turn from rest, the character's local
  // rotation is rest_world(parent)^-1 D(ancestor)^-1 D(joint) rest_world(joint),
  // where D(ancestor)^-1 D(joint) = clip_rest_world(ancestor) * (the clip's
  // rotations from the matched ancestor down to the joint) *
  // clip_rest_world(joint)^-1. So each joint's rotation is the clip's between
  // two constant turns, pre and post, both the identity where the two rest
  // poses agree joint by joint (BVH onto BVH: copied exactly, as before).
  const std::vector<Quat> clip_rest = rest_world_rotations(s);
  const std::vector<Quat> character_rest = rest_world_rotations(character);
  std::vector<Quat> pre(static_cast<std::size_t>(k), quat_identity()), post = pre;
  for (int j = 0; j < k; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const int i = source[u];
    if (i < 0) continue;
    if (j > 0) {
      int a = parent_of(character, j);
      while (source[static_cast<std::size_t>(a)] < 0) a = parent_of(character, a);
      pre[u] = normalize(conjugate(character_rest[static_cast<std::size_t>(parent_of(character, j))]) *
                         clip_rest[static_cast<std::size_t>(source[static_cast<std::size_t>(a)])]);
    }
    post[u] = normalize(conjugate(clip_rest[static_cast<std::size_t>(i)]) * character_rest[u]);
  }
  for (std::vector<Quat>* q : {&pre, &post})
    for (Quat& turn : *q)
      if (std::fabs(turn.x) + std::fabs(turn.y) + std::fabs(turn.z) < 1e-6f)
        turn = quat_identity();  // a turn below float noise: keep the copy exact

  Motion& r = out.motion;
  r.skeleton = character;
  r.frame_time = m.frame_time;
  r.source = m.source;
  r.resize(m.frame_count);
  for (int f = 0; f < m.frame_count; ++f) {
    const auto rot_in = m.frame_rotations(f);
    const auto tr_in = m.frame_translations(f);
    auto rot = r.frame_rotations(f);
    auto tr = r.frame_translations(f);
    for (int j = 0; j < k; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const int i = source[u];
      if (i < 0) {  // the rest pose's rotation; the offset from resize()
        rot[u] = character.rest_rotation(j);
        continue;
      }
      Quat q = quat_identity();
      for (int d : between[u]) q = q * rot_in[static_cast<std::size_t>(d)];
      rot[u] = between[u].empty() ? rot_in[static_cast<std::size_t>(i)]
                                  : normalize(q * rot_in[static_cast<std::size_t>(i)]);
      if (!is_identity(pre[u]) || !is_identity(post[u])) rot[u] = normalize(pre[u] * rot[u] * post[u]);
      const bool animated = j == 0 || (character.has_position_channels[u] &&
                                       s.has_position_channels[static_cast<std::size_t>(i)]);
      if (animated) {
        tr[u] = scaled(tr_in[static_cast<std::size_t>(i)], out.report.root_scale);
        if (j > 0 && !is_identity(pre[u])) tr[u] = rotate(pre[u], tr[u]);  // into the character's axes
      }
    }
  }
  return out;
}

Result<std::vector<MappingReport>> map_clips_onto_character(std::vector<Motion>& clips,
                                                            const Skeleton& character,
                                                            const JointMap& names) {
  std::vector<MappingReport> reports;
  reports.reserve(clips.size());
  for (Motion& clip : clips) {
    auto mapped = map_onto_character(std::move(clip), character, names);
    if (!mapped) return mapped.error();
    clip = std::move(mapped->motion);
    reports.push_back(std::move(mapped->report));
  }
  return reports;
}

Status check_joint_map_targets(const JointMap& names, const Skeleton& character) {
  for (std::size_t i = 0; i < names.entries.size(); ++i) {
    const JointMapEntry& e = names.entries[i];
    if (character.find(e.character_name)) continue;
    const std::string message = "'" + e.character_name + "' is no joint of the character skeleton";
    if (e.line > 0) return Error{names.file, e.line, message};
    return Error{names.file, 0, "entry " + std::to_string(i) + ": " + message};
  }
  return Ok{};
}

}  // namespace fg
