// The shipped model is reproduced byte for byte by the training command of
// models/README.md (`train-detector --drone-dir ../shared/data/drone_vehicles`,
// every option at its default): a change to the training, the channels or
// the settings of its hard-negative mining shows up here, not as a silently
// different model the next time someone trains it. Slow (~25-50 s); skips
// when the drone images are absent.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "aerostack/detection/detector_model.h"
#include "aerostack/detection/detector_training.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

TEST(ShippedModelSlowTest, TrainingCommandReproducesTheShippedModel) {
  const auto dir = testing::SharedDataPath("data/drone_vehicles");
  if (!dir) GTEST_SKIP() << "../shared/data/drone_vehicles not found";
  DetectorTrainingOptions options;
  options.drone_dir = *dir;
  DetectorTrainingReport report;
  const DetectorModel model = TrainDetector(options, BoostOptions{}, ChannelOptions{}, &report);
  std::ifstream in(DefaultDetectorModelPath(), std::ios::binary);
  ASSERT_TRUE(in) << DefaultDetectorModelPath();
  std::stringstream shipped;
  shipped << in.rdbuf();
  // Not EXPECT_EQ on the texts: 25 kB of diff would bury the report.
  const std::string trained = FormatDetectorModel(model);
  EXPECT_TRUE(trained == shipped.str())
      << "the trained model (" << trained.size() << " bytes) differs from "
      << DefaultDetectorModelPath() << " (" << shipped.str().size() << " bytes); held-out AUC "
      << report.holdout_auc << ", hard negatives " << report.hard_negatives;
}

}  // namespace
}  // namespace aerostack
