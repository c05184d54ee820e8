// Registration of all 1820 consecutive pairs of EgTest01 (acceptance
// check; slow): every pair registers with a median inlier residual
// below 0.5 px. Skips when the video is absent.
#include <gtest/gtest.h>

#include "aerostack/testing/real_registration_check.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

TEST(RealRegistrationSlowTest, EgTest01AllPairs) {
  const auto video = aerostack::testing::SharedDataPath("data/egtest01/egTest01.mp4");
  if (!video) GTEST_SKIP() << "../shared/data/egtest01/egTest01.mp4 not found";
  EXPECT_EQ(testing::RegisterAll(*video, "EgTest01"), 1820);
}

}  // namespace
}  // namespace aerostack
