#include "aerostack/util/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "aerostack/util/error.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AtomicOutputFile, PartialHoldsFlushedDataUntilCommit) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/out.csv";
  AtomicOutputFile f(path);
  f.Write("a\n");
  f.Flush();
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(ReadAll(f.partial_path()), "a\n");
  f.Write("b\n");
  f.Commit();
  EXPECT_EQ(ReadAll(path), "a\nb\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
}

// A run that fails before its first output (a missing model, a bad option
// found after the outputs were opened) leaves no empty partial file; one
// that fails after writing keeps what it wrote.
TEST(AtomicOutputFile, UncommittedFileIsKeptOnlyWithData) {
  const std::string dir = testing::MakeTempDir();
  const std::string empty = dir + "/empty.csv", data = dir + "/data.csv";
  {
    AtomicOutputFile f(empty);
    EXPECT_TRUE(std::filesystem::exists(f.partial_path()));
    f.Write("");
  }
  EXPECT_FALSE(std::filesystem::exists(empty + ".partial"));
  EXPECT_FALSE(std::filesystem::exists(empty));
  {
    AtomicOutputFile f(data);
    f.Write("a\n");
  }
  EXPECT_EQ(ReadAll(data + ".partial"), "a\n");
  EXPECT_FALSE(std::filesystem::exists(data));
}

TEST(AtomicOutputFile, BadDirectoryFailsAtOnce) {
  EXPECT_THROW(AtomicOutputFile("/nonexistent_dir_xyz/out.csv"), Error);
  const std::string dir = testing::MakeTempDir();
  EXPECT_THROW(AtomicOutputFile f(dir), Error);
}

}  // namespace
}  // namespace aerostack
