// Issue 20 at the run time: a crowd whose threads cannot all start, the
// asset contract (what validate_asset accepts plays to finite motion that
// writes a readable BVH) and the loader's first look at a file.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "fatgraph/io/bvh_reader.h"
#include "fatgraph/io/bvh_writer.h"
#include "fatgraph/offline/synthesize.h"
#include "fatgraph/runtime/asset_file.h"
#include "fatgraph/runtime/crowd.h"
#include "runtime_fixtures.h"

namespace fg::rt {
namespace {

namespace fs = std::filesystem;

const test::CompiledCorpus& walk() {
  static const test::CompiledCorpus c = test::synthetic_walk_asset();
  return c;
}

// The constructor used to throw half built: unwinding destroyed the
// condition variables under the waiting workers and hung (issue 20 row 3).
void start_a_crowd_without_room_for_its_threads() {
  alarm(60);  // a hang ends as SIGALRM, not as exit 0
  std::vector<Character> chars;
  for (int i = 0; i < 20; ++i) chars.push_back(*Character::create(walk().asset, {}));
  // Room for a few 8 MB thread stacks, not for 400.
  long pages = 0;
  std::ifstream("/proc/self/statm") >> pages;
  const rlim_t room =
      static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + (64u << 20);
  const rlimit limit{room, room};
  if (::setrlimit(RLIMIT_AS, &limit) != 0) std::_Exit(5);
  try {
    Crowd crowd(std::move(chars), 400);
    std::_Exit(3);  // every thread started: the limit did not bite
  } catch (const std::system_error&) {
    std::_Exit(0);
  } catch (...) {
    std::_Exit(4);
  }
}

TEST(CrowdDeathTest, ThreadsThatCannotStartAreAnErrorNotAHang) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(start_a_crowd_without_room_for_its_threads(), ::testing::ExitedWithCode(0), "");
}

// The asset with one change, refused by the validator with `needle`.
template <class Change>
void expect_refused(Change change, const std::string& needle) {
  AssetData a = walk().asset.data();
  change(a);
  const Status s = validate_asset(a, "crafted.fg");
  ASSERT_FALSE(s) << needle;
  EXPECT_NE(s.error().message.find(needle), std::string::npos) << s.error().message;
  EXPECT_EQ(s.error().to_string().find('\n'), std::string::npos);
  // And the loader refuses the same bytes (checksum and length are right).
  EXPECT_FALSE(deserialize_asset(serialize_asset(a), "crafted.fg"));
}

TEST(AssetContract, HugeRootsBadNamesAndFarOffsetsAreRefused) {
  ASSERT_TRUE(walk().asset.checked());
  ASSERT_TRUE(validate_asset(walk().asset.data(), "walk.fg"));
  // Row 5: finite but huge roots (a root x alternating +-3e38; a 0xFF byte).
  expect_refused(
      [](AssetData& a) {
        for (std::size_t f = 0; f < a.roots.size(); ++f) a.roots[f].x = f % 2 ? 3e38f : -3e38f;
      },
      "root sample 0");
  for (const float v : {2e6f, -2e6f, 3.4e38f, std::nanf(""), INFINITY}) {
    expect_refused([v](AssetData& a) { a.roots[7].z = v; }, "root sample 7");
    expect_refused([v](AssetData& a) { a.roots[7].height = v; }, "root sample 7");
  }
  expect_refused(
      [](AssetData& a) {
        a.roots[9].heading = 5e6f;
        a.roots[9].cos_heading = std::cos(5e6f);
        a.roots[9].sin_heading = std::sin(5e6f);
      },
      "root sample 9");
  // Row 6: names our BVH reader could not read back, offsets above 1e6 m.
  expect_refused([](AssetData& a) { a.skeleton.names[2] = "Left\nLeg"; }, "joint 2");
  expect_refused([](AssetData& a) { a.skeleton.names[2] = std::string(257, 'x'); }, "256 bytes");
  expect_refused([](AssetData& a) { a.skeleton.names[2] = "Leg "; }, "space");
  expect_refused([](AssetData& a) { a.skeleton.names[2] = std::string("a\0b", 3); }, "control");
  expect_refused([](AssetData& a) { a.skeleton.offsets[1].y = 2e9f; }, "joint 1's offset");
  expect_refused(
      [](AssetData& a) {
        a.skeleton.end_sites.push_back({a.joint_count() - 1, {0.0f, 1e7f, 0.0f}});
      },
      "end site");
  // Row 15: end sites without bound (100,000 made the viewer crawl).
  expect_refused(
      [](AssetData& a) {
        a.skeleton.end_sites.assign(100000, EndSite{a.joint_count() - 1, {0.0f, 0.1f, 0.0f}});
      },
      "end sites");
  // Row 15: a grid weight the player refuses (below -1).
  if (!walk().asset.grid_entries().empty())
    expect_refused(
        [](AssetData& a) {
          GridEntry& e = a.grid_entries[0];
          e.weight = -1.5f;
        },
        "bad weight");
  // A name with inner spaces is what the reader takes (some exporters).
  AssetData spaced = walk().asset.data();
  spaced.skeleton.names[2] = "Left Up Leg";
  EXPECT_TRUE(validate_asset(spaced, "spaced.fg"));
}

TEST(AssetContract, WhatTheValidatorAcceptsPlaysFiniteAndReadsBack) {
  // Roots and offsets near the bounds: accepted, played to finite motion,
  // written and read back by our own reader.
  AssetData a = walk().asset.data();
  for (std::size_t f = 0; f < a.roots.size(); ++f) a.roots[f].x = f % 2 ? 9e5f : -9e5f;
  a.skeleton.offsets[1].y = 9e5f;
  Result<Asset> near = Asset::build(a, "near.fg");
  ASSERT_TRUE(near) << near.error().to_string();
  SynthesisOptions o;
  o.seconds = 5.0;
  auto s = synthesize(*near, {}, o, "");
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->nan_frames, 0);
  const fs::path dir = fs::temp_directory_path() / ("fg_contract_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "near.bvh").string();
  ASSERT_TRUE(save_bvh(out, s->motion));
  auto back = read_bvh(out);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->frame_count, s->motion.frame_count);
  fs::remove_all(dir);
}

// The probe's family "a byte of a small asset's root table set to 0xFF"
// (and two flips): each damaged asset is refused in one line, or it plays to
// finite motion whose BVH our reader reads back (72 of 91 frames were NaN).
TEST(AssetContract, EveryDamagedRootByteIsRefusedOrPlaysFinite) {
  const AssetData& base = walk().asset.data();
  int refused = 0, played = 0;
  for (std::size_t f = 0; f < base.roots.size(); f += 101)
    for (std::size_t byte = 0; byte < sizeof(RootSample); ++byte)
      for (const int change : {-1, 0x80, 0x01}) {
        AssetData a = base;
        auto* p = reinterpret_cast<unsigned char*>(&a.roots[f]) + byte;
        *p = change < 0 ? 0xFF : static_cast<unsigned char>(*p ^ change);
        auto loaded = deserialize_asset(serialize_asset(a), "damaged.fg");
        if (!loaded) {
          EXPECT_EQ(loaded.error().to_string().find('\n'), std::string::npos);
          ++refused;
          continue;
        }
        SynthesisOptions o;
        o.seconds = 3.0;
        auto s = synthesize(*loaded, {}, o, "");
        ASSERT_TRUE(s) << s.error().to_string();
        ASSERT_EQ(s->nan_frames, 0) << "frame " << f << " byte " << byte;
        std::ostringstream text;
        write_bvh(text, s->motion);
        auto back = parse_bvh(text.str(), "damaged.bvh");
        ASSERT_TRUE(back) << back.error().to_string();
        ++played;
      }
  EXPECT_GT(refused, 0);
  EXPECT_GT(played, 0);
}

// The probe's whole sweep (issue 20's closing note): every payload byte of a
// small asset set three ways (0xFF, ^0x80, ^0x01) with the checksum
// recomputed, and every truncation; each refused, or played 3 s with no NaN
// into a BVH our reader reads. About 250,000 cases and minutes of work, so
// run on demand: fatgraph_runtime_tests --gtest_also_run_disabled_tests
// --gtest_filter='*ProbeSweep*' (it prints the counts).
TEST(AssetContract, DISABLED_ProbeSweepEveryByteThreeWaysAndEveryTruncation) {
  std::vector<Motion> clips;
  std::vector<std::string> names;
  for (int seed = 1; seed <= 2; ++seed) {
    SyntheticWalkOptions o;
    o.steps = 4;
    o.seed = static_cast<std::uint64_t>(seed);
    auto w = generate_synthetic_walk(o);
    ASSERT_TRUE(w);
    clips.push_back(w->motion);
    names.push_back("w" + std::to_string(seed) + ".bvh");
  }
  const std::vector<std::uint8_t> base =
      serialize_asset(test::compile_clips(std::move(clips), std::move(names)).asset.data());
  long cases = 0, refused = 0, played = 0, nan_outputs = 0, unreadable = 0;
  auto play = [&](const std::vector<std::uint8_t>& bytes) {
    ++cases;
    auto a = deserialize_asset(bytes, "d.fg");
    if (!a) {
      ++refused;
      return;
    }
    SynthesisOptions o;
    o.seconds = 3.0;
    auto s = synthesize(*a, {}, o, "");
    if (!s) {
      ++refused;
      return;
    }
    ++played;
    bool finite = s->nan_frames == 0;
    for (int f = 0; f < s->motion.frame_count && finite; ++f)
      for (const Vec3& t : s->motion.frame_translations(f)) finite = finite && is_finite(t);
    if (!finite) {
      ++nan_outputs;
      return;
    }
    std::ostringstream text;
    write_bvh(text, s->motion);
    if (!parse_bvh(text.str(), "d.bvh")) ++unreadable;
  };
  constexpr std::size_t kHeader = 32, kHashAt = 24;  // asset_file.cpp's header
  for (std::size_t at = kHeader; at < base.size(); ++at)
    for (int k = 0; k < 3; ++k) {
      std::vector<std::uint8_t> b = base;
      b[at] = k == 0 ? 0xFF : static_cast<std::uint8_t>(b[at] ^ (k == 1 ? 0x80 : 0x01));
      if (b[at] == base[at]) continue;
      std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a of the payload
      for (std::size_t i = kHeader; i < b.size(); ++i) {
        h ^= b[i];
        h *= 0x100000001b3ull;
      }
      std::memcpy(b.data() + kHashAt, &h, sizeof h);
      play(b);
    }
  for (std::size_t n = 0; n < base.size(); ++n)
    play(std::vector<std::uint8_t>(base.begin(), base.begin() + static_cast<std::ptrdiff_t>(n)));
  std::printf(
      "%zu-byte asset: %ld cases, %ld refused, %ld played, %ld NaN outputs, %ld unreadable\n",
      base.size(), cases, refused, played, nan_outputs, unreadable);
  EXPECT_EQ(nan_outputs, 0);
  EXPECT_EQ(unreadable, 0);
}

TEST(AssetLoader, ALargeNonAssetIsNamedSoAndMissingFilesSayWhy) {
  const fs::path dir = fs::temp_directory_path() / ("fg_loader_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // Row 12: 3.9 GB of zeros (sparse) is "not a fatgraph asset", read or not.
  const fs::path zeros = dir / "z.fg";
  std::ofstream(zeros).close();
  std::error_code ec;
  fs::resize_file(zeros, 3900ull << 20, ec);
  if (!ec) {
    auto r = load_asset(zeros.string());
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("not a fatgraph asset"), std::string::npos)
        << r.error().message;
  }
  // Row 15: a missing file and a symlink loop say which.
  auto missing = load_asset((dir / "missing.fg").string());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("No such file"), std::string::npos)
      << missing.error().message;
  fs::create_symlink(dir / "loop_b.fg", dir / "loop_a.fg");
  fs::create_symlink(dir / "loop_a.fg", dir / "loop_b.fg");
  auto loop = load_asset((dir / "loop_a.fg").string());
  ASSERT_FALSE(loop);
  EXPECT_NE(loop.error().message.find("symbolic links"), std::string::npos) << loop.error().message;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fg::rt
