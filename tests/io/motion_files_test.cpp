#include "fatgraph/io/motion_files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fg {
namespace {

namespace fs = std::filesystem;

TEST(MotionFiles, FoldersBecomeTheirMotionFilesSortedAndFilesStayAsGiven) {
  const fs::path dir =
      fs::temp_directory_path() / ("fg_motion_files_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "inner.bvh");  // a folder, whatever its name says
  for (const char* name : {"b.amc", "A.BVH", "notes.txt", "c.bvh.bak", "walk.Bvh"})
    std::ofstream(dir / name) << "x";
  const std::string missing = (dir / "missing.bvh").string();
  const std::vector<std::string> files = expand_motion_inputs({dir.string(), missing});
  const std::vector<std::string> expected = {(dir / "A.BVH").string(), (dir / "b.amc").string(),
                                             (dir / "walk.Bvh").string(), missing};
  EXPECT_EQ(files, expected);
  EXPECT_TRUE(has_motion_extension("x/y.AMC"));
  EXPECT_FALSE(has_motion_extension("x/y.asf"));
  EXPECT_FALSE(has_motion_extension("bvh"));
  // A corpus a user names: the same files, but a folder without any is an
  // error naming it, and so is an empty list.
  auto named = motion_files_of({dir.string(), missing});
  ASSERT_TRUE(named) << named.error().to_string();
  EXPECT_EQ(*named, expected);
  fs::create_directories(dir / "none");
  std::ofstream(dir / "none" / "notes.txt") << "x";
  auto none = motion_files_of({dir.string(), (dir / "none").string()});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(none.error().file, (dir / "none").string());
  EXPECT_EQ(motion_files_of({}).error().code, ErrorCode::kInvalidArgument);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fg
