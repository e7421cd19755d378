// The compiled asset on disk: a round trip keeps every value, and no
// corrupt, truncated or hostile file is ever accepted or read out of bounds.
#include "fatgraph/runtime/asset_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include "fatgraph/runtime/character.h"
#include "runtime_fixtures.h"

namespace fg::rt {
namespace {

// A tiny asset by hand: 4 joints (one leg), 2 hubs, 2 fat edges (0 -> 1 ->
// 0), one of two members; small enough to damage every byte of it in a test.
AssetData tiny_data() {
  AssetData a;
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

Asset tiny_asset() {
  Result<Asset> a = Asset::build(tiny_data(), "tiny");
  EXPECT_TRUE(a) << a.error().to_string();
  return a ? std::move(*a) : Asset{};
}

TEST(AssetFile, TinyAssetIsValidAndRoundTripsExactly) {
  const AssetData a = tiny_data();
  ASSERT_TRUE(validate_asset(a, "tiny")) << validate_asset(a, "tiny").error().to_string();
  const auto bytes = serialize_asset(a);
  auto b = deserialize_asset(bytes, "tiny.fg");
  ASSERT_TRUE(b) << b.error().to_string();
  EXPECT_TRUE(b->checked());
  EXPECT_EQ(serialize_asset(b->data()), bytes);
  EXPECT_EQ(b->skeleton().names, a.skeleton.names);
  EXPECT_EQ(b->fat_edges()[1].name, "back");
  EXPECT_EQ(b->hubs()[1].out_edges, std::vector<std::int32_t>{1});
  ASSERT_EQ(b->legs().size(), 1u);
  EXPECT_EQ(b->legs()[0].knee, 2);
  EXPECT_EQ(b->data().contacts, a.contacts);
  EXPECT_EQ(
      std::memcmp(b->rotations().data(), a.rotations.data(), a.rotations.size() * sizeof(float)),
      0);
}

// Immutable by type: every view is of const data, so code holding an Asset
// (a character, a crowd's threads) cannot change it.
static_assert(std::is_const_v<std::remove_reference_t<decltype(Asset{}.fat_edges()[0])>>);
static_assert(std::is_const_v<std::remove_reference_t<decltype(Asset{}.roots()[0])>>);
static_assert(std::is_const_v<std::remove_reference_t<decltype(Asset{}.rotations()[0])>>);
static_assert(std::is_const_v<std::remove_reference_t<decltype(Asset{}.skeleton())>>);
static_assert(std::is_const_v<std::remove_reference_t<decltype(Asset{}.hubs()[0])>>);

// Only build() makes a checked asset, and a character refuses any other.
TEST(AssetFile, OnlyBuiltAssetsAreCheckedAndCharactersRefuseTheRest) {
  const Asset empty;
  EXPECT_FALSE(empty.checked());
  auto refused = Character::create(empty);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().field, "asset");

  AssetData broken = tiny_data();
  broken.hubs[1].out_edges.clear();
  auto bad = Asset::build(broken, "broken.fg");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().file, "broken.fg");
  EXPECT_NE(bad.error().message.find("no fat edge leaving it"), std::string::npos);

  Asset good = tiny_asset();
  ASSERT_TRUE(good.checked());
  EXPECT_TRUE(Character::create(good));
  // Giving the data back leaves the asset empty and unchecked again.
  const AssetData back = std::move(good).release();
  EXPECT_FALSE(good.checked());  // NOLINT(bugprone-use-after-move): documented state
  EXPECT_EQ(good.frame_count(), 0);
  EXPECT_EQ(serialize_asset(back), serialize_asset(tiny_data()));
}

TEST(AssetFile, EveryFlippedByteIsRefused) {
  const auto bytes = serialize_asset(tiny_data());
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
  const auto bytes = serialize_asset(tiny_data());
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
  auto check = [](const std::function<void(AssetData&)>& damage, const std::string& expect) {
    AssetData a = tiny_data();
    damage(a);
    // serialize_asset writes any data, valid or not.
    const auto bytes = serialize_asset(a);
    auto r = deserialize_asset(bytes, "hostile.fg");
    ASSERT_FALSE(r) << expect;
    EXPECT_NE(r.error().message.find(expect), std::string::npos) << r.error().message;
    // Asset::build refuses the same data with the same words.
    auto built = Asset::build(a, "hostile.fg");
    ASSERT_FALSE(built) << expect;
    EXPECT_EQ(built.error().message, r.error().message);
  };
  check([](AssetData& a) { a.members[1].segment = 99; }, "names no segment");
  check([](AssetData& a) { a.members[2].time_map_first = 1 << 30; }, "time map");
  check([](AssetData& a) { a.time_maps[9] = 0.2f; }, "strictly increasing");
  check([](AssetData& a) { a.segments[2].frame_count = 1000; }, "outside the frame arrays");
  check([](AssetData& a) { a.fat_edges[0].to_hub = 7; }, "hubs that do not exist");
  check([](AssetData& a) { a.hubs[1].out_edges = {0}; }, "does not leave it");
  check([](AssetData& a) { a.hubs[1].out_edges.clear(); }, "no fat edge leaving it");
  check([](AssetData& a) { a.rotations[5] = std::nanf(""); }, "unit quaternion");
  check([](AssetData& a) { a.roots[2].height = INFINITY; }, "root sample");
  check([](AssetData& a) { a.skeleton.parents[1] = 5; }, "");
  check([](AssetData& a) { a.fps = 0.0; }, "working rate");
  check([](AssetData& a) { a.rotations.pop_back(); }, "rotations hold");
  check([](AssetData& a) { a.legs[0].knee = 0; }, "do not descend");
  check([](AssetData& a) { a.legs[0].contact = 9; }, "names no joint");
  check([](AssetData& a) { a.contacts.pop_back(); }, "contacts hold");
  check([](AssetData& a) { a.contacts[3] = 2; }, "neither 0 nor 1");
  check([](AssetData& a) { a.legs[0].hinge = {2.0f, 0.0f, 0.0f}; }, "hinge");
}

TEST(AssetFile, HeaderErrorsSayWhatIsWrong) {
  auto bytes = serialize_asset(tiny_data());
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
  EXPECT_EQ(serialize_asset(loaded->data()), serialize_asset(tiny_data()));
  EXPECT_FALSE(load_asset(dir.string()));  // a directory
  EXPECT_FALSE(load_asset((dir / "missing.fg").string()));
  EXPECT_FALSE(load_asset("/dev/zero"));  // not a regular file
  // An unchecked asset (the only kind that is not valid) is not written.
  const Status unchecked = save_asset((dir / "bad.fg").string(), Asset{});
  ASSERT_FALSE(unchecked);
  EXPECT_EQ(unchecked.error().code, ErrorCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.fg"));
  std::filesystem::remove_all(dir);
}

TEST(AssetFile, CompiledSyntheticWalkRoundTrips) {
  const auto c = test::synthetic_walk_asset();
  const auto bytes = serialize_asset(c.asset.data());
  auto back = deserialize_asset(bytes, "walk.fg");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(serialize_asset(back->data()), bytes);
  // Derived on loading, not stored: the same as the compiled asset's.
  EXPECT_GT(c.asset.angular_acceleration_p99(), 0.0f);
  EXPECT_EQ(back->angular_acceleration_p99(), c.asset.angular_acceleration_p99());
  EXPECT_GT(c.asset.rotation_step_max(), 0.0f);
  EXPECT_EQ(back->rotation_step_max(), c.asset.rotation_step_max());
}

}  // namespace
}  // namespace fg::rt
