// glTF 2.0 output through tinygltf. Section numbers refer to the glTF 2.0
// specification (https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html).
#include "fatgraph/io/gltf_writer.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <string_view>
#include <vector>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/io/rest_pose.h"
#include "unique_names.h"

// The implementation is compiled here and only here, without tinygltf's
// image codecs: fatgraph writes no textures.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

namespace fg {

namespace {

namespace fs = std::filesystem;

// A GLB's chunk lengths are uint32 (§4.4.3): one buffer holds at most 4 GiB,
// less the headers.
constexpr std::uint64_t kMaxBufferBytes = std::uint64_t{0xFFFFFFFF} - 64;
// JOINTS_0 holds unsigned shorts (§3.7.3.1), so a skin names fewer joints.
constexpr std::size_t kMaxSkinJoints = 65535;
constexpr int kPrismSides = 6;
// Vertices and indices of one bone's prism: a quad per side (its own
// vertices, for flat normals) and two capped hexagons (a centre and a ring).
constexpr std::size_t kPrismVertices = kPrismSides * 4 + 2 * (kPrismSides + 1);
constexpr std::size_t kPrismIndices = kPrismSides * 6 + 2 * kPrismSides * 3;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// glTF strings are UTF-8 (§3.2), and the JSON writer throws on anything
// else; names from motion files need not be. Invalid bytes become U+FFFD.
std::string utf8_text(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::size_t len = b < 0x80           ? 1
                      : (b >> 5) == 0x6  ? 2
                      : (b >> 4) == 0xE  ? 3
                      : (b >> 3) == 0x1E ? 4
                                         : 0;
    bool valid = len > 0 && i + len <= s.size();
    std::uint32_t cp = len == 1 ? b : len == 2 ? (b & 0x1Fu) : len == 3 ? (b & 0x0Fu) : (b & 0x07u);
    for (std::size_t k = 1; valid && k < len; ++k) {
      const auto c = static_cast<unsigned char>(s[i + k]);
      valid = (c >> 6) == 0x2;
      cp = (cp << 6) | (c & 0x3Fu);
    }
    // Overlong forms, surrogates and values past U+10FFFF are invalid too.
    if (valid && ((len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) ||
                  (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF)))
      valid = false;
    if (valid) {
      out.append(s.substr(i, len));
      i += len;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

// Appends typed arrays to the model's one buffer: a buffer view each
// (§3.6.2.4: offsets aligned to the component size; 4 bytes keeps every
// type aligned) and an accessor over it.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) { model_.buffers.resize(1); }

  int add(const void* bytes, std::size_t size, int target) {
    std::vector<unsigned char>& data = model_.buffers[0].data;
    data.resize((data.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = size;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + size);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  // An accessor of `count` elements of `type` (TINYGLTF_TYPE_*) of floats,
  // with the element-wise min and max that §3.6.2.5 asks of animation
  // inputs and POSITION.
  int floats(const std::vector<float>& values, int type, int components, int target, bool bounds) {
    tinygltf::Accessor a;
    a.bufferView = add(values.data(), values.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = type;
    a.count = values.size() / static_cast<std::size_t>(components);
    if (bounds) {
      a.minValues.assign(static_cast<std::size_t>(components), std::numeric_limits<double>::max());
      a.maxValues.assign(static_cast<std::size_t>(components),
                         std::numeric_limits<double>::lowest());
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::size_t c = i % static_cast<std::size_t>(components);
        a.minValues[c] = std::min(a.minValues[c], static_cast<double>(values[i]));
        a.maxValues[c] = std::max(a.maxValues[c], static_cast<double>(values[i]));
      }
    }
    return push(std::move(a));
  }

  template <typename T>
  int integers(const std::vector<T>& values, int component_type, int type, int components,
               int target) {
    tinygltf::Accessor a;
    a.bufferView = add(values.data(), values.size() * sizeof(T), target);
    a.componentType = component_type;
    a.type = type;
    a.count = values.size() / static_cast<std::size_t>(components);
    return push(std::move(a));
  }

 private:
  int push(tinygltf::Accessor a) {
    model_.accessors.push_back(std::move(a));
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  tinygltf::Model& model_;
};

bool translated(const Skeleton& s, int j) {
  return j == 0 || (static_cast<std::size_t>(j) < s.has_position_channels.size() &&
                    s.has_position_channels[static_cast<std::size_t>(j)]);
}

// Whether joint j's translation ever differs from its offset: such a joint
// needs a translation channel whatever its file's channels said.
bool leaves_offset(const Motion& m, int j) {
  const Vec3 o = m.skeleton.offsets[static_cast<std::size_t>(j)];
  for (int f = 0; f < m.frame_count; ++f) {
    const Vec3 t = m.frame_translations(f)[static_cast<std::size_t>(j)];
    if (t.x != o.x || t.y != o.y || t.z != o.z) return true;
  }
  return false;
}

struct Bone {
  int joint = 0;  // the joint it turns with (the bone's parent end)
  Vec3 from{}, to{};
};

// The figure: a hexagonal prism around every bone of the zero-rotation
// pose, rigidly bound to the bone's joint. Vertices are in the bind pose
// (world = model space of the skinned mesh node, §3.7.3.3).
struct Figure {
  std::vector<float> positions, normals, weights;
  std::vector<std::uint16_t> joints;
  std::vector<std::uint32_t> indices;
};

void add_prism(Figure& fig, const Bone& bone) {
  const Vec3 axis = bone.to - bone.from;
  const double len = length(axis);
  const Vec3 d = axis / static_cast<float>(len);
  // A side axis from the world axis least along the bone.
  const Vec3 helper = std::fabs(d.x) <= std::fabs(d.y) && std::fabs(d.x) <= std::fabs(d.z)
                          ? Vec3{1, 0, 0}
                          : (std::fabs(d.y) <= std::fabs(d.z) ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  const Vec3 u = normalize(cross(d, helper));
  const Vec3 v = cross(d, u);  // (u, v, d) is right-handed
  const float radius = static_cast<float>(std::min(0.1 * len, 0.03));
  constexpr double kPi = 3.14159265358979323846;
  auto ring = [&](double angle) {
    return u * static_cast<float>(std::cos(angle)) + v * static_cast<float>(std::sin(angle));
  };
  const auto base = static_cast<std::uint32_t>(fig.positions.size() / 3);
  auto vertex = [&](Vec3 p, Vec3 n) {
    fig.positions.insert(fig.positions.end(), {p.x, p.y, p.z});
    const Vec3 nn = normalize(n);
    fig.normals.insert(fig.normals.end(), {nn.x, nn.y, nn.z});
    fig.joints.insert(fig.joints.end(), {static_cast<std::uint16_t>(bone.joint), 0, 0, 0});
    fig.weights.insert(fig.weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
  };
  // Sides: quad k spans ring corners k and k + 1, its normal halfway.
  // Triangles wind counter-clockwise seen from outside (front faces, §3.7.2.1).
  for (int k = 0; k < kPrismSides; ++k) {
    const double a0 = 2 * kPi * k / kPrismSides, a1 = 2 * kPi * (k + 1) / kPrismSides;
    const Vec3 n = ring(0.5 * (a0 + a1));
    vertex(bone.from + ring(a0) * radius, n);
    vertex(bone.from + ring(a1) * radius, n);
    vertex(bone.to + ring(a1) * radius, n);
    vertex(bone.to + ring(a0) * radius, n);
    const std::uint32_t q = base + static_cast<std::uint32_t>(4 * k);
    fig.indices.insert(fig.indices.end(), {q, q + 1, q + 2, q, q + 2, q + 3});
  }
  // Caps: a fan around each end's centre.
  for (const bool top : {false, true}) {
    const Vec3 centre = top ? bone.to : bone.from;
    const Vec3 n = top ? d : -d;
    const auto c = static_cast<std::uint32_t>(fig.positions.size() / 3);
    vertex(centre, n);
    for (int k = 0; k < kPrismSides; ++k)
      vertex(centre + ring(2 * kPi * k / kPrismSides) * radius, n);
    for (std::uint32_t k = 0; k < kPrismSides; ++k) {
      const std::uint32_t a = c + 1 + k, b = c + 1 + (k + 1) % kPrismSides;
      if (top)
        fig.indices.insert(fig.indices.end(), {c, a, b});
      else
        fig.indices.insert(fig.indices.end(), {c, b, a});
    }
  }
}

struct Written {
  tinygltf::Model model;
  bool binary = false;
};

Result<Written> build_model(const std::string& path, const Motion& m,
                            const GltfWriteOptions& options) {
  const std::string ext = lower_extension(path);
  if (ext != ".glb" && ext != ".gltf")
    return Error{path, 0,
                 "a glTF file must end in .glb (binary) or .gltf (JSON), not '" +
                     utf8_text(ext.empty() ? std::string("no extension") : ext) + "'",
                 ErrorCode::kInvalidArgument};
  if (Status valid = validate_motion(m); !valid) {
    Error e = valid.error();
    e.file = path;
    e.message = "cannot write this motion: " + e.message;
    return e;
  }
  if (m.frame_count < 1) return Error{path, 0, "cannot write a motion of no frames"};

  const Skeleton& s = m.skeleton;
  const int n = s.joint_count();
  const auto un = static_cast<std::size_t>(n);
  std::vector<bool> moves(un);
  std::size_t moving = 0;
  for (int j = 0; j < n; ++j) {
    moves[static_cast<std::size_t>(j)] = translated(s, j) || leaves_offset(m, j);
    moving += moves[static_cast<std::size_t>(j)] ? 1 : 0;
  }
  // The buffer's size before building it: times, rotations, translations,
  // then the figure and its bind matrices.
  const auto frames = static_cast<std::uint64_t>(m.frame_count);
  std::uint64_t bytes = frames * 4 + frames * un * 16 + frames * moving * 12 + 64;
  std::vector<Bone> bones;
  if (options.skin) {
    std::vector<Vec3> rest(un);
    for (int j = 0; j < n; ++j) {
      const int p = s.parents[static_cast<std::size_t>(j)];
      rest[static_cast<std::size_t>(j)] = (p < 0 ? Vec3{} : rest[static_cast<std::size_t>(p)]) +
                                          s.offsets[static_cast<std::size_t>(j)];
      if (p >= 0)
        bones.push_back({p, rest[static_cast<std::size_t>(p)], rest[static_cast<std::size_t>(j)]});
    }
    for (const EndSite& e : s.end_sites)
      bones.push_back({e.joint, rest[static_cast<std::size_t>(e.joint)],
                       rest[static_cast<std::size_t>(e.joint)] + e.offset});
    std::erase_if(bones, [](const Bone& b) { return length(b.to - b.from) < kGltfMinBoneLength; });
    if (bones.empty())
      return Error{path, 0,
                   "a skinned figure needs a bone longer than 1e-6 m, and this skeleton has none",
                   ErrorCode::kInvalidArgument, "skin"};
    if (un + s.end_sites.size() > kMaxSkinJoints)
      return Error{path, 0,
                   "a skin holds at most 65535 joints (with end sites); this skeleton has " +
                       std::to_string(un + s.end_sites.size()),
                   ErrorCode::kUnsupported, "skin"};
    bytes += bones.size() * kPrismVertices * (12 + 12 + 8 + 16) + bones.size() * kPrismIndices * 4 +
             (un + s.end_sites.size()) * 64;
  }
  if (bytes > kMaxBufferBytes)
    return Error{path, 0,
                 "the motion needs " + std::to_string(bytes) +
                     " bytes of glTF buffer, more than one buffer's 4 GiB: write fewer frames",
                 ErrorCode::kUnsupported};

  // Key times (§3.11: LINEAR samplers need strictly increasing inputs), as
  // the floats the file holds.
  std::vector<float> times(static_cast<std::size_t>(m.frame_count));
  for (int f = 0; f < m.frame_count; ++f) {
    times[static_cast<std::size_t>(f)] = static_cast<float>(f * m.frame_time);
    if (f > 0 && !(times[static_cast<std::size_t>(f)] > times[static_cast<std::size_t>(f) - 1]))
      return Error{path, 0,
                   "frame " + std::to_string(f) + " at " + std::to_string(f * m.frame_time) +
                       " s falls on the time of the frame before it in a 32-bit float: the clip "
                       "is too long for its frame rate to be written as glTF"};
  }
  if (!std::isfinite(times.back()))
    return Error{path, 0, "the clip lasts longer than a 32-bit float holds in seconds"};

  Written out;
  out.binary = ext == ".glb";
  tinygltf::Model& model = out.model;
  model.asset.version = "2.0";
  model.asset.generator = "fatgraph";
  BufferWriter buffer(model);
  UniqueNames names;

  // Nodes 0..n-1 are the joints (same indices), then the end sites.
  model.nodes.resize(un);
  for (int j = 0; j < n; ++j) {
    tinygltf::Node& node = model.nodes[static_cast<std::size_t>(j)];
    node.name = names.take(utf8_text(s.names[static_cast<std::size_t>(j)]));
    const Vec3 o = s.offsets[static_cast<std::size_t>(j)];
    node.translation = {o.x, o.y, o.z};
    node.rotation = {0.0, 0.0, 0.0, 1.0};
    const int p = s.parents[static_cast<std::size_t>(j)];
    if (p >= 0) model.nodes[static_cast<std::size_t>(p)].children.push_back(j);
  }
  std::vector<int> end_nodes;
  for (const EndSite& e : s.end_sites) {
    tinygltf::Node node;
    node.name = names.take(model.nodes[static_cast<std::size_t>(e.joint)].name + "_end");
    node.translation = {e.offset.x, e.offset.y, e.offset.z};
    const int index = static_cast<int>(model.nodes.size());
    model.nodes.push_back(std::move(node));
    model.nodes[static_cast<std::size_t>(e.joint)].children.push_back(index);
    end_nodes.push_back(index);
  }

  // The animation (§3.11): one sampler per channel, all on one time input.
  tinygltf::Animation anim;
  const std::string stem = utf8_text(fs::path(m.source).stem().string());
  anim.name = stem.empty() ? std::string("take") : stem;
  const int input = buffer.floats(times, TINYGLTF_TYPE_SCALAR, 1, 0, true);
  auto channel = [&](int node, const char* target, int output) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    anim.samplers.push_back(sampler);
    tinygltf::AnimationChannel c;
    c.sampler = static_cast<int>(anim.samplers.size()) - 1;
    c.target_node = node;
    c.target_path = target;
    anim.channels.push_back(c);
  };
  std::vector<float> values;
  for (int j = 0; j < n; ++j) {
    values.clear();
    values.reserve(static_cast<std::size_t>(m.frame_count) * 4);
    double px = 0, py = 0, pz = 0, pw = 1;  // the key before, for the hemisphere
    for (int f = 0; f < m.frame_count; ++f) {
      const Quat q = m.frame_rotations(f)[static_cast<std::size_t>(j)];
      double w = q.w, x = q.x, y = q.y, z = q.z;
      const double norm = std::sqrt(w * w + x * x + y * y + z * z);
      w /= norm, x /= norm, y /= norm, z /= norm;
      if (w * pw + x * px + y * py + z * pz < 0) w = -w, x = -x, y = -y, z = -z;
      pw = w, px = x, py = y, pz = z;
      // glTF's order is (x, y, z, w) (§5.18, node.rotation).
      values.insert(values.end(), {static_cast<float>(x), static_cast<float>(y),
                                   static_cast<float>(z), static_cast<float>(w)});
    }
    channel(j, "rotation", buffer.floats(values, TINYGLTF_TYPE_VEC4, 4, 0, false));
    if (!moves[static_cast<std::size_t>(j)]) continue;
    values.clear();
    for (int f = 0; f < m.frame_count; ++f) {
      const Vec3 t = m.frame_translations(f)[static_cast<std::size_t>(j)];
      values.insert(values.end(), {t.x, t.y, t.z});
    }
    channel(j, "translation", buffer.floats(values, TINYGLTF_TYPE_VEC3, 3, 0, false));
  }
  model.animations.push_back(std::move(anim));

  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  if (options.skin) {
    Figure fig;
    fig.positions.reserve(bones.size() * kPrismVertices * 3);
    fig.indices.reserve(bones.size() * kPrismIndices);
    for (const Bone& b : bones) add_prism(fig, b);

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] =
        buffer.floats(fig.positions, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    prim.attributes["NORMAL"] =
        buffer.floats(fig.normals, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    prim.attributes["JOINTS_0"] =
        buffer.integers(fig.joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, 4,
                        TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["WEIGHTS_0"] =
        buffer.floats(fig.weights, TINYGLTF_TYPE_VEC4, 4, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    if (fig.positions.size() / 3 <= std::numeric_limits<std::uint16_t>::max()) {
      const std::vector<std::uint16_t> shorts(fig.indices.begin(), fig.indices.end());
      prim.indices = buffer.integers(shorts, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                     TINYGLTF_TYPE_SCALAR, 1, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
      prim.indices = buffer.integers(fig.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                     TINYGLTF_TYPE_SCALAR, 1, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    tinygltf::Material material;
    material.name = "figure";
    material.pbrMetallicRoughness.baseColorFactor = {0.8, 0.75, 0.7, 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.7;
    model.materials.push_back(std::move(material));
    prim.material = 0;
    tinygltf::Mesh mesh;
    mesh.name = "figure";
    mesh.primitives.push_back(std::move(prim));
    model.meshes.push_back(std::move(mesh));

    // Inverse bind matrices (§3.7.3.2): the zero-rotation pose's world
    // transforms are translations, so each inverse is the negated world
    // position, column-major with the translation in elements 12..14.
    tinygltf::Skin skin;
    skin.name = "skeleton";
    skin.skeleton = 0;
    std::vector<float> ibm;
    std::vector<Vec3> rest(model.nodes.size());
    std::vector<int> parent_of(model.nodes.size(), -1);
    for (std::size_t i = 0; i < model.nodes.size(); ++i)
      for (int c : model.nodes[i].children)
        parent_of[static_cast<std::size_t>(c)] = static_cast<int>(i);
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {  // parents come first
      const std::vector<double>& t = model.nodes[i].translation;
      const Vec3 local{static_cast<float>(t[0]), static_cast<float>(t[1]),
                       static_cast<float>(t[2])};
      rest[i] = (parent_of[i] < 0 ? Vec3{} : rest[static_cast<std::size_t>(parent_of[i])]) + local;
      skin.joints.push_back(static_cast<int>(i));
      const std::array<float, 16> mat{1, 0, 0, 0, 0,          1,          0,          0,
                                      0, 0, 1, 0, -rest[i].x, -rest[i].y, -rest[i].z, 1};
      ibm.insert(ibm.end(), mat.begin(), mat.end());
    }
    skin.inverseBindMatrices = buffer.floats(ibm, TINYGLTF_TYPE_MAT4, 16, 0, false);
    model.skins.push_back(std::move(skin));

    // The skinned mesh's node sits at the scene's root without a transform
    // of its own: the skin's joints place it (§3.7.3.3).
    tinygltf::Node figure;
    figure.name = names.take("figure");
    figure.mesh = 0;
    figure.skin = 0;
    scene.nodes.push_back(static_cast<int>(model.nodes.size()));
    model.nodes.push_back(std::move(figure));
  }
  model.scenes.push_back(std::move(scene));
  model.defaultScene = 0;
  return out;
}

}  // namespace

bool gltf_writing_supported() { return true; }

Status save_gltf(const std::string& path, const Motion& motion, const GltfWriteOptions& options) {
  // Nodes and the figure's bind matrices are written in the zero-rotation
  // pose: a rig with a rest pose of its own (read from a glTF or FBX rig)
  // makes that rest its zero pose first, so that the file reads back with
  // the same rest (and binds its figure in it).
  const bool rezero = !motion.skeleton.rest_rotations.empty() && validate_motion(motion).ok();
  const Motion rezeroed = rezero ? with_rest_as_zero_pose(motion) : Motion{};
  auto built = build_model(path, rezero ? rezeroed : motion, options);
  if (!built) return built.error();
  return write_file_atomically(path, [&](std::ostream& stream) -> Status {
    // tinygltf's JSON writer may throw (allocation): an error, never an escape.
    try {
      tinygltf::TinyGLTF writer;
      if (!writer.WriteGltfSceneToStream(&built->model, stream, !built->binary, built->binary))
        return Error{path, 0, "cannot write the glTF file", ErrorCode::kIo};
    } catch (const std::exception& e) {
      return Error{path, 0, std::string("cannot write the glTF file: ") + e.what(), ErrorCode::kIo};
    }
    return Ok{};
  });
}

}  // namespace fg
