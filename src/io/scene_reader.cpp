#include "fatgraph/io/scene_reader.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/io/import.h"
#include "scene_container.h"

namespace fg {

namespace {

constexpr std::uint64_t kMaxSceneBytes = 2ull << 30;

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

const char* format_of(const std::string& ext) {
  if (ext == ".fbx") return "fbx";
  if (ext == ".gltf" || ext == ".glb") return "gltf";
  if (ext == ".dae") return "collada";
  return "scene";
}

// The format as people write it, for messages.
const char* format_title(const std::string& ext) {
  if (ext == ".fbx") return "an FBX";
  if (ext == ".gltf" || ext == ".glb") return "a glTF";
  if (ext == ".dae") return "a Collada";
  return "a scene";
}

// A parser's message made safe for one terminal line: hostile files put
// their own bytes into Assimp's errors.
std::string one_line(std::string_view text) {
  std::string out;
  for (char c : text.substr(0, 200)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out.empty() ? "no reason given" : out;
}

std::optional<double> metadata_number(const aiScene& scene, std::string_view key) {
  const aiMetadata* md = scene.mMetaData;
  if (!md) return std::nullopt;
  for (unsigned i = 0; i < md->mNumProperties; ++i) {
    if (std::string_view(md->mKeys[i].C_Str()) != key || !md->mValues[i].mData) continue;
    const void* d = md->mValues[i].mData;
    switch (md->mValues[i].mType) {
      case AI_BOOL:
        return *static_cast<const bool*>(d) ? 1.0 : 0.0;
      case AI_INT32:
        return *static_cast<const std::int32_t*>(d);
      case AI_UINT64:
        return static_cast<double>(*static_cast<const std::uint64_t*>(d));
      case AI_FLOAT:
        return *static_cast<const float*>(d);
      case AI_DOUBLE:
        return *static_cast<const double*>(d);
      default:
        return std::nullopt;
    }
  }
  return std::nullopt;
}

// FBX's axis system (GlobalSettings) as the rotation that takes it to
// fatgraph's: right (CoordAxis) to +X, up (UpAxis) to +Y, front (FrontAxis)
// to +Z, each with its sign. Y-up files give the identity; 3ds Max's Z-up,
// front -Y, gives (x, y, z) -> (x, z, -y), as convert_z_up_to_y_up() does.
Result<aiMatrix4x4> fbx_axes(const aiScene& scene, const std::string& path) {
  const auto axis = [&](const char* key, double fallback) {
    return metadata_number(scene, key).value_or(fallback);
  };
  const double up = axis("UpAxis", 1), front = axis("FrontAxis", 2), coord = axis("CoordAxis", 0);
  const double signs[3] = {axis("CoordAxisSign", 1), axis("UpAxisSign", 1),
                           axis("FrontAxisSign", 1)};
  const double axes[3] = {coord, up, front};
  bool used[3] = {false, false, false};
  for (double a : axes) {
    if (!(a == 0 || a == 1 || a == 2) || used[static_cast<int>(a)])
      return Error{path, 0,
                   "the file's axis system (CoordAxis, UpAxis, FrontAxis) is not one of each of "
                   "X, Y and Z"};
    used[static_cast<int>(a)] = true;
  }
  aiMatrix4x4 m;  // identity; rows become the file's axes
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m[r][c] = (c == static_cast<int>(axes[r])) ? (signs[r] < 0 ? -1.0f : 1.0f) : 0.0f;
  if (m.Determinant() < 0)
    return Error{path, 0,
                 "the file's axis system is left-handed (a mirror of fatgraph's); such files are "
                 "not supported",
                 ErrorCode::kUnsupported};
  return m;
}

std::vector<std::string> take_names_of(const aiScene& scene) {
  std::vector<std::string> names;
  for (unsigned a = 0; a < scene.mNumAnimations; ++a) {
    std::string name(scene.mAnimations[a]->mName.C_Str());
    if (name.empty()) name = "take " + std::to_string(a + 1);
    if (std::find(names.begin(), names.end(), name) != names.end())
      name += " (" + std::to_string(a + 1) + ")";
    names.push_back(std::move(name));
  }
  return names;
}

std::string listed(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < 12; ++i)
    out += (i ? ", '" : "'") + one_line(names[i]) + "'";
  if (names.size() > 12) out += ", ...";
  return out;
}

// One parsed scene; the importer owns it.
struct OpenScene {
  Assimp::Importer importer;
  const aiScene* scene = nullptr;
};

// Whether the bytes start as the extension's format does. Assimp, handed
// bytes its hinted importer refuses, tries every other format it knows (OBJ,
// 3DS, ...): checked here, a .fbx is read as FBX or not at all.
bool looks_like(const std::string& ext, std::string_view bytes) {
  const std::string_view head = bytes.substr(0, 4096);
  const std::size_t text = head.find_first_not_of(" \t\r\n\xef\xbb\xbf");
  if (ext == ".fbx")
    return head.starts_with("Kaydara FBX Binary") ||
           head.find("FBXHeaderExtension") != std::string_view::npos ||
           head.find("; FBX ") != std::string_view::npos;
  if (ext == ".glb") return head.starts_with("glTF");
  if (ext == ".gltf") return text != std::string_view::npos && head[text] == '{';
  if (ext == ".dae") return head.find("<COLLADA") != std::string_view::npos;
  return false;
}

// Parses the bytes of `path` (a .gltf from its path, when `from_path`: its
// buffers may be files beside it).
Status parse_scene(std::string_view bytes, const std::string& path, OpenScene& open,
                   bool from_path = false) {
  const std::string ext = lower_extension(path);
  // Pivots collapsed into one transform per node: otherwise the FBX
  // importer inserts "$AssimpFbx$" helper nodes between a bone and its parent.
  open.importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  const unsigned steps = aiProcess_ValidateDataStructure;
  if (bytes.empty())
    return Error{path, 0, std::string("is empty: expected ") + format_title(ext) + " file"};
  if (!looks_like(ext, bytes))
    return Error{path, 0,
                 std::string("does not begin as ") + format_title(ext) +
                     " file does (its header or first element is missing)"};
  if (const std::string fault = scene_container_fault(ext, bytes); !fault.empty())
    return Error{path, 0, std::string("is refused as ") + format_title(ext) + " file: " + fault};
  try {
    // A .gltf names its buffers by file: only the file system finds them.
    if (from_path)
      open.scene = open.importer.ReadFile(path, steps);
    else
      open.scene = open.importer.ReadFileFromMemory(bytes.data(), bytes.size(), steps,
                                                    ext.empty() ? "" : ext.c_str() + 1);
  } catch (...) {
    open.scene = nullptr;
  }
  if (!open.scene) {
    // Assimp names a buffer read from memory "$$$___magic___$$$.EXT".
    std::string why = one_line(open.importer.GetErrorString());
    const std::string magic = "$$$___magic___$$$" + ext;
    for (std::size_t at; (at = why.find(magic)) != std::string::npos;)
      why.replace(at, magic.size(), std::filesystem::path(path).filename().string());
    return Error{path, 0,
                 std::string("not ") + format_title(ext) + " file Assimp can read: " + why};
  }
  if (open.scene->mNumAnimations == 0 || !open.scene->mRootNode)
    return Error{path, 0,
                 "holds no animation (a mesh or a rig alone): fatgraph reads animated skeletons"};
  return Ok{};
}

// Whether `name` is `parent` + "_end", or that + "_" and a number.
bool is_end_site_name(std::string_view name, std::string_view parent) {
  const std::string_view tail = "_end";
  if (!name.starts_with(parent)) return false;
  std::string_view rest = name.substr(parent.size());
  if (!rest.starts_with(tail)) return false;
  rest.remove_prefix(tail.size());
  if (rest.empty()) return true;
  if (rest.size() < 2 || rest.front() != '_') return false;
  return rest.substr(1).find_first_not_of("0123456789") == std::string_view::npos;
}

// `m` without the joints `tip` marks (leaves), each an end site of its
// parent at its offset instead.
Motion with_tips_as_end_sites(const Motion& m, const std::vector<char>& tip) {
  const Skeleton& s = m.skeleton;
  const int joints = s.joint_count();
  Motion out;
  out.source = m.source;
  out.frame_time = m.frame_time;
  std::vector<int> index(static_cast<std::size_t>(joints), -1);
  std::vector<Quat> rest;
  for (int j = 0; j < joints; ++j) {
    const auto u = static_cast<std::size_t>(j);
    if (tip[u]) continue;
    const int p = s.parents[u];
    index[u] =
        out.skeleton.add_joint(s.names[u], p < 0 ? -1 : index[static_cast<std::size_t>(p)],
                               s.offsets[u], s.rotation_orders[u], s.has_position_channels[u]);
    if (!s.rest_rotations.empty()) rest.push_back(s.rest_rotations[u]);
  }
  out.skeleton.rest_rotations = std::move(rest);
  for (int j = 0; j < joints; ++j)
    if (tip[static_cast<std::size_t>(j)])
      out.skeleton.end_sites.push_back(
          {index[static_cast<std::size_t>(s.parents[static_cast<std::size_t>(j)])],
           s.offsets[static_cast<std::size_t>(j)]});
  for (const EndSite& e : s.end_sites)
    out.skeleton.end_sites.push_back({index[static_cast<std::size_t>(e.joint)], e.offset});
  out.resize(m.frame_count);
  for (int f = 0; f < m.frame_count; ++f)
    for (int j = 0; j < joints; ++j)
      if (const int k = index[static_cast<std::size_t>(j)]; k >= 0) {
        out.frame_rotations(f)[static_cast<std::size_t>(k)] =
            m.frame_rotations(f)[static_cast<std::size_t>(j)];
        out.frame_translations(f)[static_cast<std::size_t>(k)] =
            m.frame_translations(f)[static_cast<std::size_t>(j)];
      }
  return out;
}

// Sampling one node's local transform from its channel (or its rest).
struct Track {
  const aiNode* node = nullptr;
  const aiNodeAnim* channel = nullptr;  // null: the rest transform throughout
  aiVector3D rest_t, rest_s{1, 1, 1};
  aiQuaternion rest_r;
};

struct Local {
  aiVector3D t, s;
  aiQuaternion r;
};

template <class Key, class Value, class Blend>
Value sample_keys(const Key* keys, unsigned n, double time, Value rest, Blend blend) {
  if (n == 0) return rest;
  if (time <= keys[0].mTime) return keys[0].mValue;
  if (time >= keys[n - 1].mTime) return keys[n - 1].mValue;
  const Key* b =
      std::upper_bound(keys, keys + n, time, [](double t, const Key& k) { return t < k.mTime; });
  const Key* a = b - 1;
  const double span = b->mTime - a->mTime;
  const double u = span > 0 ? (time - a->mTime) / span : 0.0;
  return blend(a->mValue, b->mValue, static_cast<float>(u));
}

Local sample(const Track& track, double time) {
  const aiNodeAnim* c = track.channel;
  if (!c) return {track.rest_t, track.rest_s, track.rest_r};
  const auto lerp3 = [](const aiVector3D& a, const aiVector3D& b, float u) {
    return a + (b - a) * u;
  };
  const auto slerp4 = [](const aiQuaternion& a, const aiQuaternion& b, float u) {
    aiQuaternion out;
    aiQuaternion::Interpolate(out, a, b, u);  // along the shorter arc
    return out;
  };
  return {sample_keys(c->mPositionKeys, c->mNumPositionKeys, time, track.rest_t, lerp3),
          sample_keys(c->mScalingKeys, c->mNumScalingKeys, time, track.rest_s, lerp3),
          sample_keys(c->mRotationKeys, c->mNumRotationKeys, time, track.rest_r, slerp4)};
}

bool finite3(const aiVector3D& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Key times finite and in order, values finite, rotations not zero.
template <class Key, class Check>
bool keys_usable(const Key* keys, unsigned n, Check value_ok) {
  for (unsigned k = 0; k < n; ++k) {
    if (!std::isfinite(keys[k].mTime) || !value_ok(keys[k].mValue)) return false;
    if (k > 0 && keys[k].mTime < keys[k - 1].mTime) return false;
  }
  return true;
}

bool channel_usable(const aiNodeAnim& c) {
  const auto quat_ok = [](const aiQuaternion& q) {
    const double n = double(q.w) * q.w + double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z;
    return std::isfinite(n) && n > 1e-12;
  };
  return (c.mNumPositionKeys == 0 || c.mPositionKeys) &&
         (c.mNumRotationKeys == 0 || c.mRotationKeys) &&
         (c.mNumScalingKeys == 0 || c.mScalingKeys) &&
         keys_usable(c.mPositionKeys, c.mNumPositionKeys, finite3) &&
         keys_usable(c.mScalingKeys, c.mNumScalingKeys, finite3) &&
         keys_usable(c.mRotationKeys, c.mNumRotationKeys, quat_ok);
}

// A uniform positive scale factor, or 0 when the scale is not one.
float uniform_scale(const aiVector3D& s) {
  const float m = std::max({std::fabs(s.x), std::fabs(s.y), std::fabs(s.z)});
  if (!(s.x > 0 && s.y > 0 && s.z > 0) || !std::isfinite(m)) return 0.0f;
  if (std::fabs(s.x - s.y) > 1e-3f * m || std::fabs(s.x - s.z) > 1e-3f * m) return 0.0f;
  return (s.x + s.y + s.z) / 3.0f;
}

Quat to_quat(const aiQuaternion& q) { return normalize(Quat{q.w, q.x, q.y, q.z}); }
Vec3 to_vec(const aiVector3D& v) { return {v.x, v.y, v.z}; }

bool same_local(const Local& a, const Local& b) {
  const auto close = [](const aiVector3D& x, const aiVector3D& y) {
    return (x - y).Length() <= 1e-6f * (1.0f + x.Length());
  };
  // Keys are floats that are not quite unit: compare directions.
  const auto norm = [](const aiQuaternion& q) {
    return std::sqrt(double(q.w) * q.w + double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z);
  };
  const double d = std::fabs(double(a.r.w) * b.r.w + double(a.r.x) * b.r.x + double(a.r.y) * b.r.y +
                             double(a.r.z) * b.r.z) /
                   (norm(a.r) * norm(b.r));
  return close(a.t, b.t) && close(a.s, b.s) && d >= 1.0 - 1e-10;
}

// Where the take starts and ends, in ticks, and how far apart its frames lie
// (the median gap of the busiest channel's keys, made a whole fraction of the span).
struct TakeTiming {
  double first = 0, last = 0;
  double key_fps = 0;  // 0: one key time, no rate known
};

TakeTiming take_timing(const aiAnimation& anim, double ticks_per_second) {
  TakeTiming t;
  bool any = false;
  const aiNodeAnim* busiest = nullptr;
  unsigned busiest_keys = 0;
  const auto extend = [&](double a, double b) {
    t.first = any ? std::min(t.first, a) : a;
    t.last = any ? std::max(t.last, b) : b;
    any = true;
  };
  for (unsigned c = 0; c < anim.mNumChannels; ++c) {
    const aiNodeAnim& ch = *anim.mChannels[c];
    if (ch.mNumPositionKeys)
      extend(ch.mPositionKeys[0].mTime, ch.mPositionKeys[ch.mNumPositionKeys - 1].mTime);
    if (ch.mNumRotationKeys)
      extend(ch.mRotationKeys[0].mTime, ch.mRotationKeys[ch.mNumRotationKeys - 1].mTime);
    if (ch.mNumScalingKeys)
      extend(ch.mScalingKeys[0].mTime, ch.mScalingKeys[ch.mNumScalingKeys - 1].mTime);
    if (ch.mNumRotationKeys > busiest_keys) {
      busiest = &ch;
      busiest_keys = ch.mNumRotationKeys;
    }
  }
  const double span = t.last - t.first;
  if (!busiest || busiest_keys < 2 || !(span > 0)) return t;
  std::vector<double> gaps;
  for (unsigned k = 1; k < busiest_keys; ++k) {
    const double g = busiest->mRotationKeys[k].mTime - busiest->mRotationKeys[k - 1].mTime;
    if (g > 0) gaps.push_back(g);
  }
  if (gaps.empty()) return t;
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  // The busiest channel's span over whole intervals is exact where one gap
  // is not (glTF stores each key time as a float); other channels may start
  // or end elsewhere (Collada's scale keys at 0), so they do not count here.
  const double own =
      busiest->mRotationKeys[busiest_keys - 1].mTime - busiest->mRotationKeys[0].mTime;
  const double intervals = std::max(1.0, std::round(own / gaps[gaps.size() / 2]));
  double fps = intervals * ticks_per_second / own;
  if (std::fabs(fps - std::round(fps)) <= 2e-4 * fps) fps = std::round(fps);
  t.key_fps = fps;
  return t;
}

Result<SceneMotion> motion_of_take(const aiScene& scene, const std::string& path,
                                   const SceneReadOptions& options) {
  const std::vector<std::string> takes = take_names_of(scene);
  unsigned which = 0;
  if (options.take.empty()) {
    if (takes.size() > 1)
      return Error{path, 0,
                   "holds " + std::to_string(takes.size()) + " takes (" + listed(takes) +
                       "): name one as FILE:TAKE",
                   ErrorCode::kInvalidArgument, "take"};
  } else {
    const auto it = std::find(takes.begin(), takes.end(), options.take);
    if (it == takes.end())
      return Error{path, 0,
                   "has no take '" + one_line(options.take) + "' (it holds " + listed(takes) + ")",
                   ErrorCode::kNotFound, "take"};
    which = static_cast<unsigned>(it - takes.begin());
  }
  const aiAnimation& anim = *scene.mAnimations[which];
  const std::string take = takes[which];
  const std::string where = "take '" + one_line(take) + "'";

  // The nodes the skeleton must hold: animated ones and skinned bones.
  std::unordered_map<const aiNode*, const aiNodeAnim*> channel_of;
  std::vector<const aiNode*> wanted;
  for (unsigned c = 0; c < anim.mNumChannels; ++c) {
    const aiNodeAnim* ch = anim.mChannels[c];
    const aiNode* node = scene.mRootNode->FindNode(ch->mNodeName);
    if (!node)
      return Error{path, 0,
                   where + " animates node '" + one_line(ch->mNodeName.C_Str()) +
                       "' that the scene does not hold"};
    if (!channel_usable(*ch))
      return Error{path, 0,
                   where + ": node '" + one_line(ch->mNodeName.C_Str()) +
                       "' has keys that are not finite, not in time order, or a zero rotation"};
    channel_of[node] = ch;
    wanted.push_back(node);
  }
  for (unsigned m = 0; m < scene.mNumMeshes; ++m)
    for (unsigned b = 0; b < scene.mMeshes[m]->mNumBones; ++b)
      if (const aiNode* n = scene.mRootNode->FindNode(scene.mMeshes[m]->mBones[b]->mName))
        wanted.push_back(n);
  if (wanted.empty()) return Error{path, 0, where + " animates no node"};

  // Their lowest common ancestor, and every node on the way down to them.
  std::unordered_set<const aiNode*> needed;
  const auto chain_to_root = [](const aiNode* n) {
    std::vector<const aiNode*> up;
    for (; n; n = n->mParent) up.push_back(n);
    std::reverse(up.begin(), up.end());
    return up;
  };
  std::vector<const aiNode*> common = chain_to_root(wanted[0]);
  for (const aiNode* n : wanted) {
    const std::vector<const aiNode*> up = chain_to_root(n);
    std::size_t k = 0;
    while (k < common.size() && k < up.size() && common[k] == up[k]) ++k;
    common.resize(k);
    for (const aiNode* p : up) needed.insert(p);
  }
  if (common.empty()) return Error{path, 0, where + ": the animated nodes share no root"};
  // Below them, every node that holds no mesh is a joint too: the static
  // bones a take leaves unkeyed (fingers, a head's end).
  {
    std::vector<const aiNode*> open(wanted.begin(), wanted.end());
    while (!open.empty()) {
      const aiNode* n = open.back();
      open.pop_back();
      for (unsigned c = 0; c < n->mNumChildren; ++c) {
        const aiNode* kid = n->mChildren[c];
        if (kid->mNumMeshes == 0 && needed.insert(kid).second) open.push_back(kid);
      }
    }
  }
  const aiNode* top = common.back();
  const auto needed_children = [&](const aiNode* n) {
    std::vector<const aiNode*> kids;
    for (unsigned c = 0; c < n->mNumChildren; ++c)
      if (needed.count(n->mChildren[c])) kids.push_back(n->mChildren[c]);
    return kids;
  };
  const auto track_of = [&](const aiNode* n) {
    Track t;
    t.node = n;
    const auto it = channel_of.find(n);
    if (it != channel_of.end()) t.channel = it->second;
    n->mTransformation.Decompose(t.rest_s, t.rest_r, t.rest_t);
    return t;
  };

  // Timing: the keys' own rate unless the caller gives one.
  const double tps = anim.mTicksPerSecond > 0 ? anim.mTicksPerSecond : 1.0;
  const TakeTiming timing = take_timing(anim, tps);
  double fps = options.fps.value_or(timing.key_fps);
  if (!(fps > 0)) fps = options.fps_if_unknown.value_or(0.0);
  if (!(fps > 0) && timing.last > timing.first)
    return Error{path, 0, where + ": its key times do not tell its frame rate; give the rate",
                 ErrorCode::kInvalidArgument, "source_fps"};
  if (!(fps > 0)) fps = 30.0;  // one key time: a single frame, whatever the rate
  if (!std::isfinite(fps) || fps > kMaxImportFps)
    return Error{path, 0, where + ": a frame rate over 10000 fps", ErrorCode::kInvalidInput};
  const double seconds = (timing.last - timing.first) / tps;
  const double frame_estimate = std::round(seconds * fps) + 1.0;

  // The world above the skeleton: the scene's nodes over it, turned to Y up.
  aiMatrix4x4 axes;
  if (lower_extension(path) == ".fbx") {
    auto turned = fbx_axes(scene, path);
    if (!turned) return turned.error();
    axes = *turned;
  }
  aiMatrix4x4 above = axes;
  for (std::size_t k = 0; k + 1 < common.size(); ++k) above = above * common[k]->mTransformation;
  // An armature object or a static scene root at the top of the tree, over
  // one child, goes into that world too: the skeleton starts at its body.
  for (;;) {
    const std::vector<const aiNode*> kids = needed_children(top);
    if (kids.size() != 1) break;
    const Track t = track_of(top);
    const Local first = sample(t, timing.first);
    bool constant = true;
    for (double f = 0; constant && f < frame_estimate && f < 1e6; ++f)
      constant = same_local(first, sample(t, timing.first + f * tps / fps));
    if (!constant) break;
    above = above * aiMatrix4x4(first.s, first.r, first.t);
    top = kids[0];
  }

  // The joints, depth first from the top.
  std::vector<Track> tracks;
  std::vector<int> parents;
  {
    std::vector<std::pair<const aiNode*, int>> stack{{top, -1}};
    while (!stack.empty()) {
      const auto [n, parent] = stack.back();
      stack.pop_back();
      if (tracks.size() >= static_cast<std::size_t>(kMaxSceneJoints))
        return Error{
            path, 0,
            where + ": the skeleton has more than " + std::to_string(kMaxSceneJoints) + " joints"};
      const int index = static_cast<int>(tracks.size());
      tracks.push_back(track_of(n));
      parents.push_back(parent);
      const std::vector<const aiNode*> kids = needed_children(n);
      for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back({*it, index});
    }
  }
  if (tracks.size() < 2)
    return Error{
        path, 0,
        where + " animates one node ('" + one_line(top->mName.C_Str()) + "'), not a skeleton"};
  const int joints = static_cast<int>(tracks.size());
  if (frame_estimate > kMaxResampledFrames || frame_estimate * joints > kMaxResampledSamples)
    return Error{path, 0,
                 where + " lasts " + std::to_string(seconds) + " s: at " + std::to_string(fps) +
                     " fps that is more frames than the limit of " +
                     std::to_string(kMaxResampledFrames) + " (or " +
                     std::to_string(kMaxResampledSamples) + " joint samples)"};
  const int frames = static_cast<int>(frame_estimate);

  aiVector3D above_s, above_t;
  aiQuaternion above_r;
  above.Decompose(above_s, above_r, above_t);
  const float above_scale = uniform_scale(above_s);
  if (above.Determinant() <= 0 || above_scale <= 0)
    return Error{path, 0, where + ": the nodes above the skeleton scale it unevenly or mirror it",
                 ErrorCode::kUnsupported};

  SceneMotion out;
  out.format = format_of(lower_extension(path));
  out.take = take;
  Motion& m = out.motion;
  m.source = path;
  m.frame_time = 1.0 / fps;
  for (int j = 0; j < joints; ++j) {
    std::string name = tracks[j].node->mName.C_Str();
    if (name.empty()) name = "node " + std::to_string(j);
    if (m.skeleton.find(name))
      return Error{path, 0, where + ": two joints are named '" + one_line(name) + "'"};
    m.skeleton.add_joint(std::move(name), parents[j], Vec3{}, RotationOrder::kZYX, j == 0);
  }
  m.frame_count = frames;
  m.rotations.resize(static_cast<std::size_t>(frames) * joints);
  m.translations.resize(static_cast<std::size_t>(frames) * joints);
  std::vector<float> world_scale(joints);
  for (int f = 0; f < frames; ++f) {
    const double time = timing.first + f * tps / fps;
    Quat* rot = m.rotations.data() + static_cast<std::size_t>(f) * joints;
    Vec3* pos = m.translations.data() + static_cast<std::size_t>(f) * joints;
    for (int j = 0; j < joints; ++j) {
      const Local l = sample(tracks[j], time);
      const float s = uniform_scale(l.s);
      if (s <= 0)
        return Error{path, 0,
                     where + ": joint '" + m.skeleton.names[j] +
                         "' is scaled unevenly, by zero or negatively at frame " +
                         std::to_string(f) + " (fatgraph's bones are rigid)",
                     ErrorCode::kUnsupported};
      if (j == 0) {
        const Quat r0 = to_quat(above_r);
        rot[0] = normalize(r0 * to_quat(l.r));
        pos[0] = to_vec(above_t) + rotate(r0, to_vec(l.t) * above_scale);
        world_scale[0] = above_scale * s;
      } else {
        const int p = parents[j];
        rot[j] = to_quat(l.r);
        pos[j] = to_vec(l.t) * world_scale[p];
        world_scale[j] = world_scale[p] * s;
      }
    }
  }
  // The rig's rest pose. A skinned mesh binds its bones in it: a bone's
  // world transform then is the mesh's world times its inverse bind matrix
  // (aiBone::mOffsetMatrix takes mesh space to bone space). Bones no mesh
  // binds keep their node's own rotation below their parent's rest: glTF
  // nodes hold the rest pose, and an FBX without a skin holds the pose of
  // the frame it was exported at (FBX's BindPose is not read by Assimp).
  {
    std::unordered_map<const aiNode*, aiMatrix4x4> bind;
    std::vector<std::pair<const aiNode*, aiMatrix4x4>> open{{scene.mRootNode, axes}};
    while (!open.empty()) {
      auto [n, parent_world] = open.back();
      open.pop_back();
      const aiMatrix4x4 world = parent_world * n->mTransformation;
      for (unsigned k = 0; k < n->mNumMeshes; ++k) {
        if (n->mMeshes[k] >= scene.mNumMeshes) continue;
        const aiMesh* mesh = scene.mMeshes[n->mMeshes[k]];
        for (unsigned b = 0; b < mesh->mNumBones; ++b) {
          const aiNode* bone = scene.mRootNode->FindNode(mesh->mBones[b]->mName);
          aiMatrix4x4 inverse_bind = mesh->mBones[b]->mOffsetMatrix;
          if (bone && inverse_bind.Determinant() != 0)
            bind.emplace(bone, world * inverse_bind.Inverse());
        }
      }
      for (unsigned c = 0; c < n->mNumChildren; ++c) open.push_back({n->mChildren[c], world});
    }
    std::vector<Quat> world_rest(static_cast<std::size_t>(joints)), rest = world_rest;
    bool any = false;
    for (int j = 0; j < joints; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const int p = parents[u];
      const Quat own = to_quat(tracks[u].rest_r);
      Quat w = p < 0 ? normalize(to_quat(above_r) * own)
                     : normalize(world_rest[static_cast<std::size_t>(p)] * own);
      if (const auto it = bind.find(tracks[u].node); it != bind.end()) {
        aiVector3D bs, bt;
        aiQuaternion br;
        it->second.Decompose(bs, br, bt);
        w = to_quat(br);
      }
      world_rest[u] = w;
      rest[u] = p < 0 ? w : normalize(conjugate(world_rest[static_cast<std::size_t>(p)]) * w);
      any = any || std::fabs(rest[u].x) + std::fabs(rest[u].y) + std::fabs(rest[u].z) > 1e-6f;
    }
    if (any) m.skeleton.rest_rotations = std::move(rest);
  }
  // Offsets as the first frame has them; a joint whose translation moves
  // keeps it as a channel (as the BVH reader marks one).
  for (int j = 0; j < joints; ++j) {
    const Vec3 first = m.translations[j];
    m.skeleton.offsets[j] = first;
    bool moves = j == 0;
    for (int f = 1; !moves && f < frames; ++f)
      moves = length(m.translations[static_cast<std::size_t>(f) * joints + j] - first) >
              1e-6f * (1.0f + length(first));
    m.skeleton.has_position_channels[j] = moves;
  }
  // Tips of chains: leaves that nothing keys, at a fixed offset, named as
  // their parent with "_end" (then "_2", "_3"... where taken). That is how
  // our writers and Blender's FBX export write a BVH's End Sites; they
  // become end sites again, so that a BVH written as glTF or FBX reads back
  // with its own skeleton (and height). Other static leaves are a rig's own
  // bones (a finger's tip) and stay joints, names and all.
  {
    std::vector<char> tip(static_cast<std::size_t>(joints), 0), has_child(tip.size(), 0);
    for (int j = 1; j < joints; ++j) has_child[static_cast<std::size_t>(parents[j])] = 1;
    int kept = 0;
    for (int j = 0; j < joints; ++j) {
      const auto u = static_cast<std::size_t>(j);
      tip[u] = j > 0 && !has_child[u] && !tracks[u].channel &&
               !m.skeleton.has_position_channels[u] &&
               is_end_site_name(m.skeleton.names[u],
                                m.skeleton.names[static_cast<std::size_t>(parents[j])]);
      kept += tip[u] ? 0 : 1;
    }
    if (kept >= 2 && kept < joints) m = with_tips_as_end_sites(m, tip);
  }
  if (Status s = validate_motion(m); !s) return Error{path, 0, where + ": " + s.error().message};

  const std::string ext = lower_extension(path);
  if (ext == ".fbx") {
    // UnitScaleFactor: centimetres per file unit (1 when the file says nothing).
    const double cm = metadata_number(scene, "UnitScaleFactor").value_or(1.0);
    if (!(std::isfinite(cm) && cm > 0))
      return Error{path, 0, "the file's unit (UnitScaleFactor) is not a positive number"};
    out.metres_per_unit = cm / 100.0;
  }
  return out;
}

}  // namespace

Result<SceneMotion> parse_scene_motion(std::string_view bytes, const std::string& name,
                                       const SceneReadOptions& options) {
  OpenScene open;
  if (Status s = parse_scene(bytes, name, open); !s) return s.error();
  return motion_of_take(*open.scene, name, options);
}

bool scene_files_supported() { return true; }

namespace {

// Reads the file (checks that it is a regular file of a sane size, with the
// same messages as every reader) and parses it. A .gltf is parsed from its
// path: its buffers are other files beside it.
Status open_scene_file(const std::string& path, OpenScene& open) {
  auto bytes = read_regular_file(path, kMaxSceneBytes);
  if (!bytes) return bytes.error();
  return parse_scene(*bytes, path, open, lower_extension(path) == ".gltf");
}

}  // namespace

Result<std::vector<std::string>> list_scene_takes(const std::string& path) {
  OpenScene open;
  if (Status s = open_scene_file(path, open); !s) return s.error();
  return take_names_of(*open.scene);
}

Result<SceneMotion> read_scene_motion(const std::string& path, const SceneReadOptions& options) {
  OpenScene open;
  if (Status s = open_scene_file(path, open); !s) return s.error();
  return motion_of_take(*open.scene, path, options);
}

}  // namespace fg
