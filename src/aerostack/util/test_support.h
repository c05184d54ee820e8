// Helpers shared by the unit tests (linked into every test via
// aerostack_test_main).
#pragma once

#include <optional>
#include <string>

namespace aerostack::testing {

// Absolute path of `relative` inside ../shared (the AEROSTACK_SHARED
// environment variable, set by ctest), or nullopt if it does not exist. Tests
// that need real data GTEST_SKIP() with a message when this is nullopt.
std::optional<std::string> SharedDataPath(const std::string& relative);

// A fresh empty temporary directory for the running test.
std::string MakeTempDir();

}  // namespace aerostack::testing
