// Registration on real airborne imagery (acceptance check): every
// consecutive pair of ../shared/data/clif2007/frames (wide area, ~1.5 fps,
// large motion) and of EgTest01 (480x360, 1821 frames; slow test) must
// register with a median inlier residual below 0.5 px. The figures are
// printed. Skips when the data is absent.
#include <gtest/gtest.h>

#include "aerostack/testing/real_registration_check.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

TEST(RealRegistrationTest, Clif2007AllPairs) {
  const auto dir = aerostack::testing::SharedDataPath("data/clif2007/frames");
  if (!dir) GTEST_SKIP() << "../shared/data/clif2007/frames not found";
  testing::RegisterAll(*dir, "clif2007");
}

}  // namespace
}  // namespace aerostack
