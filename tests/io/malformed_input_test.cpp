// Each file in tests/data/malformed is refused with an error that names the
// file and the right line, and says what was expected (EXPECTED_BVH.tsv).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "fatgraph/io/bvh_reader.h"
#include "test_paths.h"

namespace fg {
namespace {

struct Expectation {
  std::string file;
  int line = 0;
  std::string fragment;
};

std::vector<Expectation> read_manifest(const std::string& path) {
  std::vector<Expectation> out;
  std::ifstream in(path);
  std::string row;
  while (std::getline(in, row)) {
    if (row.empty() || row[0] == '#') continue;
    std::istringstream fields(row);
    Expectation e;
    std::string line;
    std::getline(fields, e.file, '\t');
    std::getline(fields, line, '\t');
    std::getline(fields, e.fragment);
    e.line = std::stoi(line);
    out.push_back(e);
  }
  return out;
}

TEST(MalformedInput, EveryBvhFileGivesItsExpectedError) {
  const std::string dir = test::test_data_dir() + "/malformed";
  const auto expected = read_manifest(dir + "/EXPECTED_BVH.tsv");
  ASSERT_GE(expected.size(), 15u);
  std::set<std::string> covered;
  for (const Expectation& e : expected) {
    SCOPED_TRACE(e.file);
    const std::string path = dir + "/" + e.file;
    auto m = read_bvh(path);
    ASSERT_FALSE(m) << "accepted a malformed file";
    EXPECT_EQ(m.error().file, path);
    EXPECT_EQ(m.error().line, e.line) << m.error().to_string();
    EXPECT_NE(m.error().message.find(e.fragment), std::string::npos) << m.error().to_string();
    EXPECT_EQ(m.error().to_string().find('\n'), std::string::npos) << "error must be one line";
    covered.insert(e.file);
  }
  for (const auto& f : test::files_with_extension(dir, ".bvh"))
    EXPECT_TRUE(covered.count(std::filesystem::path(f).filename().string()))
        << f << " has no expectation";
}

}  // namespace
}  // namespace fg
