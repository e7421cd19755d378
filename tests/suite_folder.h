// A scratch folder per test suite: made before the suite's first test,
// removed with everything in it after its last. `Suite` names its folder by
// a `static constexpr const char* kFolderPrefix`; the process id keeps
// concurrent runs (ctest -j, the ASan and Release builds) apart. And a file's
// bytes, to compare what writers leave behind.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fg::test {

template <class Suite>
class SuiteFolder : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir() = std::filesystem::temp_directory_path() /
            (std::string(Suite::kFolderPrefix) + std::to_string(::getpid()));
    std::filesystem::create_directories(dir());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(dir(), ec);
  }
  static std::filesystem::path& dir() {
    static std::filesystem::path folder;
    return folder;
  }
  static std::string path(const std::string& name) { return (dir() / name).string(); }
};

inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace fg::test
