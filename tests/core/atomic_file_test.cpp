// write_file_atomically and read_regular_file: what a failure returns (its
// code and place) and that a failed write leaves the target as it was.
#include "fatgraph/core/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace fg {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fatgraph_atomic_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    target_ = (dir_ / "out.txt").string();
    std::ofstream(target_) << "before";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string text() const {
    std::ifstream in(target_);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  }
  int files() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
  std::string target_;
};

TEST_F(AtomicFile, WritesAndReadsBack) {
  FileStamp stamp;
  ASSERT_TRUE(read_regular_file(target_, 100, &stamp));
  const Status s = write_file_atomically(
      target_,
      [](std::ostream& out) -> Status {
        out << "after";
        return Ok{};
      },
      &stamp);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(text(), "after");
  EXPECT_EQ(files(), 1);  // no temporary left
}

TEST_F(AtomicFile, TheWritersErrorComesBackAsItIsAndTheTargetStays) {
  const Status s = write_file_atomically(target_, [](std::ostream& out) -> Status {
    out << "half";
    return Error{"", 7, "the encoder gave up", ErrorCode::kInvalidInput, "quality"};
  });
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().file, target_);  // filled in: the writer named none
  EXPECT_EQ(s.error().line, 7);
  EXPECT_EQ(s.error().message, "the encoder gave up");
  EXPECT_EQ(s.error().code, ErrorCode::kInvalidInput);
  EXPECT_EQ(s.error().field, "quality");
  EXPECT_EQ(text(), "before");
  EXPECT_EQ(files(), 1);
}

TEST_F(AtomicFile, AThrowingWriterIsAnIoErrorAndTheTargetStays) {
  const Status s = write_file_atomically(target_, [](std::ostream& out) -> Status {
    out << "half";
    throw std::runtime_error("no more");
  });
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::kIo);
  EXPECT_EQ(s.error().message, "cannot write: no more");
  EXPECT_EQ(text(), "before");
  EXPECT_EQ(files(), 1);
}

TEST_F(AtomicFile, CodesSayWhatKindOfFailure) {
  const auto missing = read_regular_file((dir_ / "none.txt").string(), 100);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(missing.error().message, "does not exist");
  EXPECT_EQ(error_code_name(missing.error().code), "not_found");

  // Another program saved the file after we read it: a conflict, not saved.
  FileStamp stamp;
  ASSERT_TRUE(read_regular_file(target_, 100, &stamp));
  fs::remove(target_);
  std::ofstream(target_) << "someone else's, longer";
  const Status late = write_file_atomically(
      target_,
      [](std::ostream& out) -> Status {
        out << "mine";
        return Ok{};
      },
      &stamp);
  ASSERT_FALSE(late);
  EXPECT_EQ(late.error().code, ErrorCode::kConflict);
  EXPECT_EQ(text(), "someone else's, longer");
  EXPECT_EQ(error_code_name(late.error().code), "conflict");
}

}  // namespace
}  // namespace fg
