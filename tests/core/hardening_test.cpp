// Issue 20's shared pieces in core: the output guard every command uses and
// the one frame-count formula.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "fatgraph/core/frame_count.h"
#include "fatgraph/core/output_guard.h"

namespace fg {
namespace {

namespace fs = std::filesystem;

TEST(OutputGuard, AnInputIsFoundThroughSymlinksHardLinksAndOtherSpellings) {
  const fs::path dir = fs::temp_directory_path() / ("fg_guard_" + std::to_string(::getpid()));
  fs::create_directories(dir / "sub");
  const std::string input = (dir / "a.fg").string();
  std::ofstream(input) << "asset";
  fs::create_symlink(input, dir / "link.fg");
  fs::create_hard_link(input, dir / "hard.fg");
  for (const std::string& out : {input, (dir / "link.fg").string(), (dir / "hard.fg").string(),
                                 (dir / "sub" / ".." / "a.fg").string()}) {
    EXPECT_TRUE(is_same_file(out, input)) << out;
    const Status s = check_output_is_no_input(out, {"", input});
    ASSERT_FALSE(s) << out;
    EXPECT_NE(s.error().to_string().find("is the input"), std::string::npos);
  }
  // A new file, another file and empty paths are not inputs.
  EXPECT_TRUE(check_output_is_no_input((dir / "new.bvh").string(), {input}));
  std::ofstream(dir / "other.fg") << "x";
  EXPECT_TRUE(check_output_is_no_input((dir / "other.fg").string(), {input, ""}));
  EXPECT_TRUE(check_output_is_no_input("", {input}));
  EXPECT_FALSE(is_same_file("", ""));
  fs::remove_all(dir);
}

TEST(FrameCount, OneDecimalLengthsAreNotOneFrameShort) {
  // floor(4.1 * 30) + 1 was 123: 4.1 * 30 is 122.99999999999999 in doubles.
  EXPECT_EQ(frame_count_for(4.1, 30.0), 124.0);
  // Every length of the first 2,000 tenths as a user types it (34 of them
  // were one frame short at 30 fps).
  for (int k = 1; k <= 2000; ++k) {
    const std::string text = std::to_string(k / 10) + "." + std::to_string(k % 10);
    const double seconds = std::strtod(text.c_str(), nullptr);
    EXPECT_EQ(frame_count_for(seconds, 30.0), 3.0 * k + 1.0) << text;
    EXPECT_EQ(frame_count_for(seconds, 120.0), 12.0 * k + 1.0) << text;
  }
  // Lengths between frames still round down.
  EXPECT_EQ(frame_count_for(0.05, 30.0), 2.0);
  EXPECT_EQ(frame_count_for(0.0, 30.0), 1.0);
  EXPECT_EQ(frame_count_for(1.0 / 30.0 - 1e-6, 30.0), 1.0);
}

}  // namespace
}  // namespace fg
