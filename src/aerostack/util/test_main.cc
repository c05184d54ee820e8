// gtest main for all aerostack tests.
#include <gtest/gtest.h>

#include "aerostack/util/test_support.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  aerostack::testing::InstallTempDirCleanup();
  return RUN_ALL_TESTS();
}
