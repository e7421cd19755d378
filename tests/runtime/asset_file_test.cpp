// The compiled asset on disk: a round trip keeps every value, and no
// corrupt, truncated or hostile file is ever accepted or read out of bounds.
#include "fatgraph/runtime/asset_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "runtime_fixtures.h"

namespace fg::rt {
namespace {

// A tiny asset by hand: 4 joints (one leg), 2 hubs, 2 fat edges (0 -> 1 ->
// 0), one of two members; small enough to damage every byte of it in a test.
Asset tiny_asset() {
  Asset a;
  a.skeleton.add_joint("hips", -1, {0.0f, 0.9f, 0.0f}, RotationOrder::kZYX, true);
  a.skeleton.add_joint("spine", 0, {0.0f, 0.2f, 0.0f});
  a.skeleton.add_joint("knee", 1, {0.0f, -0.5f, 0.0f});
  a.skeleton.add_joint("ankle", 2, {0.0f, -0.5f, 0.0f});
  a.fps = 30.0;
  const int stride = a.joint_stride();
  const int frames = 3 + 4 + 3;
  for (int f = 0; f < frames; ++f) {
    std::vector<float> frame(static_cast<std::size_t>(4 * stride), 0.0f);
    for (int j = 0; j < stride; ++j) {
      const Quat q = quat_from_axis_angle({0.0f, 0.0f, 1.0f}, 0.05f * static_cast<float>(f + j));
      frame[static_cast<std::size_t>(j)] = q.w;
      frame[static_cast<std::size_t>(stride + j)] = q.x;
      frame[static_cast<std::size_t>(2 * stride + j)] = q.y;
      frame[static_cast<std::size_t>(3 * stride + j)] = q.z;
    }
    a.rotations.insert(a.rotations.end(), frame.begin(), frame.end());
    RootSample r;
    r.z = 0.4f * static_cast<float>(f % 4);
    r.heading = 0.01f * static_cast<float>(f % 4);
    r.cos_heading = std::cos(r.heading);
    r.sin_heading = std::sin(r.heading);
    r.height = 0.9f;
    a.roots.push_back(r);
  }
  a.segments = {{0, 3, 0, 0}, {3, 4, 0, 3}, {7, 3, 0, 7}};
  a.members = {{0, 0}, {1, 3}, {2, 7}};
  a.time_maps = {0.0f, 1.0f, 2.0f,         // member 0 (reference of edge 0)
                 0.0f, 1.0f, 2.0f, 3.0f,   // member 1 (reference of edge 1)
                 0.0f, 0.5f, 1.5f, 2.0f};  // member 2, 3 frames on a 4-frame reference
  a.fat_edges = {{0, 1, 0, 1, 0, "go"}, {1, 0, 1, 2, 0, "back"}};
  a.hubs = {{"a", {0}}, {"b", {1}}};
  a.clip_names = {"clip"};
  a.legs = {{1, 2, 3, 3}};
  a.contacts = {1, 1, 0, 0, 1, 1, 0, 0, 0, 1};
  return a;
}

TEST(AssetFile, TinyAssetIsValidAndRoundTripsExactly) {
  const Asset a = tiny_asset();
  ASSERT_TRUE(validate_asset(a, "tiny")) << validate_asset(a, "tiny").error().to_string();
  const auto bytes = serialize_asset(a);
  auto b = deserialize_asset(bytes, "tiny.fg");
  ASSERT_TRUE(b) << b.error().to_string();
  EXPECT_EQ(serialize_asset(*b), bytes);
  EXPECT_EQ(b->skeleton.names, a.skeleton.names);
  EXPECT_EQ(b->fat_edges[1].name, "back");
  EXPECT_EQ(b->hubs[1].out_edges, std::vector<std::int32_t>{1});
  ASSERT_EQ(b->legs.size(), 1u);
  EXPECT_EQ(b->legs[0].knee, 2);
  EXPECT_EQ(b->contacts, a.contacts);
  EXPECT_EQ(
      std::memcmp(b->rotations.data(), a.rotations.data(), a.rotations.size() * sizeof(float)), 0);
}

TEST(AssetFile, EveryFlippedByteIsRefused) {
  const auto bytes = serialize_asset(tiny_asset());
  int refused = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (std::uint8_t flip : {std::uint8_t{0x01}, std::uint8_t{0x80}, std::uint8_t{0xff}}) {
      auto damaged = bytes;
      damaged[i] ^= flip;
      auto r = deserialize_asset(damaged, "damaged.fg");
      EXPECT_FALSE(r) << "byte " << i << " ^ " << int(flip) << " was accepted";
      if (!r) {
        ++refused;
        EXPECT_EQ(r.error().file, "damaged.fg");
        EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
      }
    }
  }
  EXPECT_EQ(refused, static_cast<int>(3 * bytes.size()));
}

TEST(AssetFile, EveryTruncationIsRefused) {
  const auto bytes = serialize_asset(tiny_asset());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto r = deserialize_asset(std::span(bytes).first(n), "cut.fg");
    EXPECT_FALSE(r) << "cut at " << n << " of " << bytes.size() << " was accepted";
  }
  auto longer = bytes;
  longer.push_back(0);
  EXPECT_FALSE(deserialize_asset(longer, "long.fg"));
}

// Damage that keeps the checksum right (a hostile file, not noise) must be
// caught by the structural checks.
TEST(AssetFile, HostileValuesWithAValidChecksumAreRefused) {
  auto check = [](const std::function<void(Asset&)>& damage, const std::string& expect) {
    Asset a = tiny_asset();
    damage(a);
    // serialize_asset's precondition is a valid asset, but it writes any one.
    const auto bytes = serialize_asset(a);
    auto r = deserialize_asset(bytes, "hostile.fg");
    ASSERT_FALSE(r) << expect;
    EXPECT_NE(r.error().message.find(expect), std::string::npos) << r.error().message;
  };
  check([](Asset& a) { a.members[1].segment = 99; }, "names no segment");
  check([](Asset& a) { a.members[2].time_map_first = 1 << 30; }, "time map");
  check([](Asset& a) { a.time_maps[9] = 0.2f; }, "strictly increasing");
  check([](Asset& a) { a.segments[2].frame_count = 1000; }, "outside the frame arrays");
  check([](Asset& a) { a.fat_edges[0].to_hub = 7; }, "hubs that do not exist");
  check([](Asset& a) { a.hubs[1].out_edges = {0}; }, "does not leave it");
  check([](Asset& a) { a.hubs[1].out_edges.clear(); }, "no fat edge leaving it");
  check([](Asset& a) { a.rotations[5] = std::nanf(""); }, "unit quaternion");
  check([](Asset& a) { a.roots[2].height = INFINITY; }, "root sample");
  check([](Asset& a) { a.skeleton.parents[1] = 5; }, "");
  check([](Asset& a) { a.fps = 0.0; }, "working rate");
  check([](Asset& a) { a.rotations.pop_back(); }, "rotations hold");
  check([](Asset& a) { a.legs[0].knee = 0; }, "do not descend");
  check([](Asset& a) { a.legs[0].contact = 9; }, "names no joint");
  check([](Asset& a) { a.contacts.pop_back(); }, "contacts hold");
  check([](Asset& a) { a.contacts[3] = 2; }, "neither 0 nor 1");
  check([](Asset& a) { a.legs[0].hinge = {2.0f, 0.0f, 0.0f}; }, "hinge");
}

TEST(AssetFile, HeaderErrorsSayWhatIsWrong) {
  auto bytes = serialize_asset(tiny_asset());
  auto r = deserialize_asset(std::span(bytes).first(4), "x.fg");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("not a fatgraph asset"), std::string::npos);
  auto v = bytes;
  v[8] = 9;  // version
  r = deserialize_asset(v, "x.fg");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("version 9"), std::string::npos);
}

TEST(AssetFile, SaveAndLoadAFileAndRefuseNonFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "fatgraph_asset_file_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "tiny.fg").string();
  ASSERT_TRUE(save_asset(path, tiny_asset()));
  auto loaded = load_asset(path);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_EQ(serialize_asset(*loaded), serialize_asset(tiny_asset()));
  EXPECT_FALSE(load_asset(dir.string()));  // a directory
  EXPECT_FALSE(load_asset((dir / "missing.fg").string()));
  EXPECT_FALSE(load_asset("/dev/zero"));  // not a regular file
  Asset bad = tiny_asset();
  bad.fat_edges.clear();
  EXPECT_FALSE(save_asset((dir / "bad.fg").string(), bad));
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.fg"));
  std::filesystem::remove_all(dir);
}

TEST(AssetFile, CompiledSyntheticWalkRoundTrips) {
  const auto c = test::synthetic_walk_asset();
  const auto bytes = serialize_asset(c.asset);
  auto back = deserialize_asset(bytes, "walk.fg");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(serialize_asset(*back), bytes);
}

}  // namespace
}  // namespace fg::rt
