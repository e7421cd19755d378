// The container checks that run before Assimp reads a scene file: a glb's
// chunk lengths, glTF's JSON nesting, FBX binary records and arrays, FBX
// ASCII braces and array counts. Each hostile file here crashed or
// allocated gigabytes in Assimp before the check (the nesting ones overflow
// its recursive parsers' stacks).
#include "scene_container.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace fg {
namespace {

// A little-endian field of `size` bytes.
std::string field(std::uint64_t v, int size) {
  std::string out;
  for (int k = 0; k < size; ++k) out += static_cast<char>((v >> (8 * k)) & 0xff);
  return out;
}

// A binary FBX writer just big enough for these tests: records with
// properties and nested records, at the offset they will have in the file.
struct FbxRecord {
  std::string name;
  std::string properties;  // already encoded
  int property_count = 0;
  std::vector<FbxRecord> nested;
};

constexpr int kVersion = 7400;  // 32-bit fields (7500 and later: 64-bit)
constexpr std::size_t kRecordHead = 13;

std::string encode(const FbxRecord& r, std::size_t at) {
  std::string body = r.name + r.properties;
  std::string children;
  if (!r.nested.empty()) {
    std::size_t child_at = at + kRecordHead + body.size();
    for (const FbxRecord& c : r.nested) {
      const std::string e = encode(c, child_at);
      children += e;
      child_at += e.size();
    }
    children += std::string(kRecordHead, '\0');
  }
  const std::size_t end = at + kRecordHead + body.size() + children.size();
  return field(end, 4) + field(static_cast<std::uint64_t>(r.property_count), 4) +
         field(r.properties.size(), 4) + static_cast<char>(r.name.size()) + body + children;
}

std::string fbx_file(const std::vector<FbxRecord>& top) {
  std::string out = std::string("Kaydara FBX Binary  ") + '\0' + '\x1a' + '\0' + field(kVersion, 4);
  for (const FbxRecord& r : top) out += encode(r, out.size());
  out += std::string(kRecordHead, '\0');
  return out + std::string(16, '\xfa');  // a footer
}

std::string int_property(std::int32_t v) { return "I" + field(static_cast<std::uint32_t>(v), 4); }

std::string array_property(char type, std::uint64_t count, std::uint32_t encoding,
                           const std::string& stored) {
  return std::string(1, type) + field(count, 4) + field(encoding, 4) + field(stored.size(), 4) +
         stored;
}

FbxRecord sound_scene() {
  FbxRecord version{"FBXVersion", int_property(kVersion), 1, {}};
  FbxRecord header{"FBXHeaderExtension", "", 0, {version}};
  FbxRecord vertices{"Vertices", array_property('d', 3, 0, std::string(24, '\0')), 1, {}};
  FbxRecord geometry{"Geometry", "S" + field(4, 4) + "Mesh", 1, {vertices}};
  FbxRecord objects{"Objects", "", 0, {geometry}};
  return FbxRecord{"", "", 0, {header, objects}};  // a holder: its nested go on top
}

TEST(SceneContainer, ASoundBinaryFbxPasses) {
  EXPECT_EQ(scene_container_fault(".fbx", fbx_file(sound_scene().nested)), "");
}

TEST(SceneContainer, ABinaryFbxArrayThatLiesAboutItsCountIsRefused) {
  // Compressed: 2^31 doubles (16 GiB) said to come from 10 bytes of deflate.
  FbxRecord root = sound_scene();
  root.nested[1].nested[0].nested[0].properties =
      array_property('d', 1u << 31, 1, std::string(10, 'x'));
  std::string fault = scene_container_fault(".fbx", fbx_file(root.nested));
  EXPECT_NE(fault.find("more than its 10 compressed bytes can hold"), std::string::npos) << fault;
  // Raw: the count says 4 values, the bytes hold 3.
  root.nested[1].nested[0].nested[0].properties = array_property('d', 4, 0, std::string(24, '\0'));
  fault = scene_container_fault(".fbx", fbx_file(root.nested));
  EXPECT_NE(fault.find("of 4 values stores 24 bytes, not 32"), std::string::npos) << fault;
  // An unknown encoding.
  root.nested[1].nested[0].nested[0].properties = array_property('d', 3, 7, std::string(24, '\0'));
  fault = scene_container_fault(".fbx", fbx_file(root.nested));
  EXPECT_NE(fault.find("has encoding 7"), std::string::npos) << fault;
}

TEST(SceneContainer, BinaryFbxRecordsOutsideTheFileOrNestedTooDeepAreRefused) {
  std::string file = fbx_file(sound_scene().nested);
  // The first record's end offset pointed past the file.
  std::string lying = file;
  lying.replace(27, 4, field(file.size() + 1000, 4));
  EXPECT_NE(scene_container_fault(".fbx", lying).find("outside the file"), std::string::npos);
  // Every truncation is refused, none read past the bytes.
  for (std::size_t n = 27; n + 16 + kRecordHead < file.size(); ++n)
    EXPECT_NE(scene_container_fault(".fbx", file.substr(0, n)), "") << n;
  // 200 levels of records, one inside the other.
  FbxRecord deep{"Leaf", int_property(1), 1, {}};
  for (int level = 0; level < 200; ++level) deep = FbxRecord{"N", "", 0, {deep}};
  const std::string fault = scene_container_fault(".fbx", fbx_file({deep}));
  EXPECT_NE(fault.find("nest deeper than 64 levels"), std::string::npos) << fault;
  // 60 levels are fine.
  FbxRecord fine{"Leaf", int_property(1), 1, {}};
  for (int level = 0; level < 60; ++level) fine = FbxRecord{"N", "", 0, {fine}};
  EXPECT_EQ(scene_container_fault(".fbx", fbx_file({fine})), "");
}

TEST(SceneContainer, AsciiFbxBracesAndArrayCountsAreChecked) {
  const std::string head =
      "; FBX 7.4.0 project file\nFBXHeaderExtension: {\n FBXVersion: 7400\n}\n";
  EXPECT_EQ(scene_container_fault(".fbx", head + "Objects: {\n V: *3 {\n  a: 1,2,3\n }\n}\n"), "");
  std::string fault =
      scene_container_fault(".fbx", head + "Objects: {\n V: *4000000000 {\n  a: 1,2,3\n }\n}\n");
  EXPECT_NE(fault.find("says more values than the file has bytes"), std::string::npos) << fault;
  std::string deep = head;
  for (int i = 0; i < 100000; ++i) deep += "A: {\n";
  fault = scene_container_fault(".fbx", deep);
  EXPECT_NE(fault.find("braces nest deeper than 64 levels"), std::string::npos) << fault;
  // Braces and stars in strings and comments are text.
  std::string quoted =
      head + "Name: \"" + std::string(100, '{') + " *99999999999\"\n; {{{{ *999999999\n";
  EXPECT_EQ(scene_container_fault(".fbx", quoted), "");
}

TEST(SceneContainer, GltfJsonNestingIsCheckedInTextAndInTheGlbChunk) {
  const std::string sound = R"({"asset":{"version":"2.0"},"nodes":[{"name":"[[[[{{{{\"]"}]})";
  EXPECT_EQ(scene_container_fault(".gltf", sound), "");
  const std::string deep = R"({"asset":{"version":"2.0"},"extras":)" + std::string(300000, '[') +
                           std::string(300000, ']') + "}";
  std::string fault = scene_container_fault(".gltf", deep);
  EXPECT_NE(fault.find("JSON nests deeper than 64 levels"), std::string::npos) << fault;
  // The same JSON as a glb's first chunk.
  auto glb = [](std::string json) {
    while (json.size() % 4) json += ' ';
    const std::string chunk = field(json.size(), 4) + "JSON" + json;
    return "glTF" + field(2, 4) + field(12 + chunk.size(), 4) + chunk;
  };
  EXPECT_EQ(scene_container_fault(".glb", glb(sound)), "");
  fault = scene_container_fault(".glb", glb(deep));
  EXPECT_NE(fault.find("JSON nests deeper than 64 levels"), std::string::npos) << fault;
  std::string lying = glb(sound);
  lying.replace(12, 4, field(1u << 30, 4));
  fault = scene_container_fault(".glb", lying);
  EXPECT_NE(fault.find("more than the file holds after it"), std::string::npos) << fault;
}

// A channel without its target in a scene without nodes crashed Assimp's
// glTF importer (fuzz_scene found it). What glTF 2.0 requires of the
// accessors and animations fatgraph reads is checked first.
TEST(SceneContainer, GltfAnimationsAndAccessorsNeedWhatTheSpecificationRequires) {
  const std::string head =
      R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
      R"("nodes":[{"name":"Lonely"}],"buffers":[{"byteLength":80}],)"
      R"("bufferViews":[{"buffer":0,"byteLength":16},{"buffer":0,"byteLength":64}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"SCALAR"},)"
      R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC4"}],)";
  auto animation = [&](const std::string& channel, const std::string& sampler) {
    return head + R"("animations":[{"samplers":[)" + sampler + R"(],"channels":[)" + channel +
           "]}]}";
  };
  const std::string sampler = R"({"input":0,"output":1})";
  const std::string channel = R"({"sampler":0,"target":{"node":0,"path":"rotation"}})";
  EXPECT_EQ(scene_container_fault(".gltf", animation(channel, sampler)), "");
  auto refused = [&](const std::string& gltf, const std::string& says) {
    const std::string fault = scene_container_fault(".gltf", gltf);
    EXPECT_NE(fault.find(says), std::string::npos) << fault;
  };
  refused(animation(R"({"sampler":0,"tarfet":{"node":0,"path":"rotation"}})", sampler),
          "animation 0's channel 0 has no \"target\"");
  refused(animation(R"({"sampler":0,"target":{"node":0}})", sampler),
          "channel 0's target has no \"path\"");
  refused(animation(R"({"sampler":0,"target":{"node":7,"path":"rotation"}})", sampler),
          "target's \"node\" is not an index below 1");
  refused(animation(R"({"sampler":3,"target":{"node":0,"path":"rotation"}})", sampler),
          "channel 0's \"sampler\" is not an index below 1");
  refused(animation(channel, R"({"input":0})"), "sampler 0 has no \"output\"");
  refused(animation(channel, R"({"input":0,"output":2})"), "is not an index below 2");
  std::string no_type = animation(channel, sampler);
  no_type.replace(no_type.find(R"("type":"VEC4")"), 13, R"("tipe":"VEC4")");
  refused(no_type, "accessor 1 has no \"type\"");
  // The same in a glb's JSON chunk.
  std::string json = animation(R"({"sampler":0})", sampler);
  while (json.size() % 4) json += ' ';
  const std::string chunk = field(json.size(), 4) + "JSON" + json;
  const std::string glb = "glTF" + field(2, 4) + field(12 + chunk.size(), 4) + chunk;
  const std::string fault = scene_container_fault(".glb", glb);
  EXPECT_NE(fault.find("has no \"target\""), std::string::npos) << fault;
}

}  // namespace
}  // namespace fg
