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

// A fresh empty temporary directory for the running test. It is removed when
// the test passes and kept (its path printed) when it fails, for a look at
// what the test wrote.
std::string MakeTempDir();

// Registers the listener that removes MakeTempDir's directories after each
// test (aerostack_test_main calls it).
void InstallTempDirCleanup();

}  // namespace aerostack::testing
