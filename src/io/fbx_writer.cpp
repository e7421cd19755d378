#include "fatgraph/io/fbx_writer.h"

#include <assimp/scene.h>

#include <assimp/Exporter.hpp>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>

#include "fatgraph/core/atomic_file.h"
#include "fatgraph/io/rest_pose.h"
#include "unique_names.h"

namespace fg {

namespace {

namespace fs = std::filesystem;

// FBX's unit is the centimetre (UnitScaleFactor 1, which Assimp writes).
constexpr double kCentimetresPerMetre = 100.0;

aiVector3D centimetres(Vec3 v) {
  return {static_cast<ai_real>(v.x * kCentimetresPerMetre),
          static_cast<ai_real>(v.y * kCentimetresPerMetre),
          static_cast<ai_real>(v.z * kCentimetresPerMetre)};
}

aiQuaternion to_ai(Quat q) { return {q.w, q.x, q.y, q.z}; }

// Gives `children` to `node` (which then owns them, as aiScene's
// destructor expects).
void adopt(aiNode* node, const std::vector<aiNode*>& children) {
  if (children.empty()) return;
  node->mNumChildren = static_cast<unsigned>(children.size());
  node->mChildren = new aiNode*[children.size()];
  for (std::size_t i = 0; i < children.size(); ++i) {
    node->mChildren[i] = children[i];
    children[i]->mParent = node;
  }
}

// The scene Assimp exports: an unnamed root (FBX's own scene root, which
// the exporter does not write as a model) holding joint 0's node.
std::unique_ptr<aiScene> make_scene(const Motion& m) {
  const Skeleton& s = m.skeleton;
  const auto n = static_cast<std::size_t>(s.joint_count());
  auto scene = std::make_unique<aiScene>();
  UniqueNames names;
  std::vector<aiNode*> nodes(n);
  std::vector<std::vector<aiNode*>> children(n);
  for (std::size_t j = 0; j < n; ++j) {
    nodes[j] = new aiNode(names.take(s.names[j]));
    nodes[j]->mTransformation =
        aiMatrix4x4(aiVector3D(1, 1, 1), aiQuaternion(), centimetres(s.offsets[j]));
    if (const int p = s.parents[j]; p >= 0)
      children[static_cast<std::size_t>(p)].push_back(nodes[j]);
  }
  for (const EndSite& e : s.end_sites) {
    auto* end = new aiNode(
        names.take(std::string(nodes[static_cast<std::size_t>(e.joint)]->mName.C_Str()) + "_end"));
    end->mTransformation = aiMatrix4x4(aiVector3D(1, 1, 1), aiQuaternion(), centimetres(e.offset));
    children[static_cast<std::size_t>(e.joint)].push_back(end);
  }
  for (std::size_t j = 0; j < n; ++j) adopt(nodes[j], children[j]);
  scene->mRootNode = new aiNode("RootNode");
  adopt(scene->mRootNode, {nodes[0]});

  auto* anim = new aiAnimation;
  const std::string stem = fs::path(m.source).stem().string();
  anim->mName = stem.empty() ? "take" : stem;
  // Assimp 5.2's FBX exporter writes key times as seconds whatever the
  // ticks per second say: the keys are given in seconds.
  anim->mTicksPerSecond = 1.0;
  // It also writes the take's end (LocalStop) as whole seconds, cut down,
  // and readers drop the keys after it: rounded up, it holds the last key.
  anim->mDuration = std::ceil((m.frame_count - 1) * m.frame_time);
  anim->mNumChannels = static_cast<unsigned>(n);
  anim->mChannels = new aiNodeAnim*[n];
  const auto frames = static_cast<unsigned>(m.frame_count);
  for (std::size_t j = 0; j < n; ++j) {
    auto* ch = new aiNodeAnim;
    anim->mChannels[j] = ch;
    ch->mNodeName = nodes[j]->mName;
    ch->mNumPositionKeys = ch->mNumRotationKeys = ch->mNumScalingKeys = frames;
    ch->mPositionKeys = new aiVectorKey[frames];
    ch->mRotationKeys = new aiQuatKey[frames];
    ch->mScalingKeys = new aiVectorKey[frames];
    Quat previous = quat_identity();
    for (unsigned f = 0; f < frames; ++f) {
      const double t = f * m.frame_time;
      Quat q = normalize(m.frame_rotations(static_cast<int>(f))[j]);
      if (dot(q, previous) < 0.0f) q = -q;  // the short way between keys
      previous = q;
      ch->mPositionKeys[f] =
          aiVectorKey(t, centimetres(m.frame_translations(static_cast<int>(f))[j]));
      ch->mRotationKeys[f] = aiQuatKey(t, to_ai(q));
      ch->mScalingKeys[f] = aiVectorKey(t, aiVector3D(1, 1, 1));
    }
  }
  scene->mNumAnimations = 1;
  scene->mAnimations = new aiAnimation*[1];
  scene->mAnimations[0] = anim;
  return scene;
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

bool fbx_writing_supported() { return true; }

Status save_fbx(const std::string& path, const Motion& motion) {
  if (lower_extension(path) != ".fbx")
    return Error{path, 0, "an FBX file's name ends in .fbx", ErrorCode::kInvalidArgument};
  // Assimp builds the whole file in memory before it is written: refused
  // before any work past what a 32-bit file offset and a sane buffer hold.
  const double joint_frames =
      static_cast<double>(motion.frame_count) * static_cast<double>(motion.joint_count());
  if (joint_frames > static_cast<double>(kMaxFbxJointFrames))
    return Error{path, 0,
                 "the motion has " + std::to_string(static_cast<long long>(joint_frames)) +
                     " joint-frames, more than FBX output takes (" +
                     std::to_string(kMaxFbxJointFrames) +
                     ", about 2 GB of FBX text): write fewer frames, or glTF",
                 ErrorCode::kUnsupported};
  if (Status valid = validate_motion(motion); !valid)
    return Error{path, 0, "cannot write this motion: " + valid.error().message,
                 ErrorCode::kInvalidArgument};
  if (motion.frame_count < 1)
    return Error{path, 0, "cannot write a motion of no frames", ErrorCode::kInvalidArgument};
  const Motion m = with_rest_as_zero_pose(motion);
  const std::unique_ptr<aiScene> scene = make_scene(m);
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = nullptr;
  try {
    // ASCII: Assimp 5.2's binary FBX writer leaves out the null records
    // that close nested lists, so neither it nor Blender reads its files
    // back ("block offset is out of range").
    blob = exporter.ExportToBlob(scene.get(), "fbxa");
  } catch (...) {
    blob = nullptr;
  }
  if (!blob)
    return Error{path, 0,
                 std::string("Assimp's FBX exporter failed: ") + exporter.GetErrorString()};
  return write_file_atomically(path, [&](std::ostream& out) -> Status {
    for (const aiExportDataBlob* b = blob; b; b = b->next)
      out.write(static_cast<const char*>(b->data), static_cast<std::streamsize>(b->size));
    return Ok{};
  });
}

}  // namespace fg
