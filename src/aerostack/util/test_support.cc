#include "aerostack/util/test_support.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <vector>

namespace aerostack::testing {

namespace fs = std::filesystem;

namespace {

// Directories MakeTempDir made for the running test.
std::vector<fs::path>& TempDirsOfCurrentTest() {
  static std::vector<fs::path> dirs;
  return dirs;
}

class TempDirCleanup : public ::testing::EmptyTestEventListener {
 public:
  void OnTestEnd(const ::testing::TestInfo& info) override {
    for (const fs::path& dir : TempDirsOfCurrentTest()) {
      if (info.result()->Failed()) {
        std::cerr << "kept the failed test's directory " << dir.string() << "\n";
      } else {
        std::error_code ec;
        fs::remove_all(dir, ec);
      }
    }
    TempDirsOfCurrentTest().clear();
  }
};

}  // namespace

std::optional<std::string> SharedDataPath(const std::string& relative) {
  const char* env = std::getenv("AEROSTACK_SHARED");
  fs::path base = env != nullptr ? fs::path(env) : fs::path("../shared");
  fs::path p = base / relative;
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  return fs::absolute(p).lexically_normal().string();
}

std::string MakeTempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = "aerostack_test";
  if (info != nullptr) name += std::string("_") + info->test_suite_name() + "_" + info->name();
  fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  TempDirsOfCurrentTest().push_back(dir);
  return dir.string();
}

void InstallTempDirCleanup() {
  ::testing::UnitTest::GetInstance()->listeners().Append(new TempDirCleanup);
}

}  // namespace aerostack::testing
