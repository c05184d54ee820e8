#include "aerostack/detection/detector_training.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "aerostack/util/error.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

TEST(DetectorTrainingTest, RocAucMatchesPairCounting) {
  std::mt19937 rng(4);
  std::vector<double> scores;
  std::vector<int> labels;
  for (int i = 0; i < 300; ++i) {
    const int y = rng() % 3 == 0 ? 1 : -1;
    scores.push_back(std::round((rng() % 1000) / 100.0 + (y > 0 ? 2.0 : 0.0)));  // many ties
    labels.push_back(y);
  }
  double wins = 0, pairs = 0;
  for (size_t i = 0; i < scores.size(); ++i)
    for (size_t j = 0; j < scores.size(); ++j)
      if (labels[i] > 0 && labels[j] < 0) {
        pairs += 1;
        wins += scores[i] > scores[j] ? 1.0 : scores[i] == scores[j] ? 0.5 : 0.0;
      }
  EXPECT_NEAR(RocAuc(scores, labels), wins / pairs, 1e-12);
  EXPECT_EQ(RocAuc({1, 2, 3, 4}, {-1, -1, 1, 1}), 1.0);
  EXPECT_EQ(RocAuc({1, 2, 3, 4}, {1, 1, -1, -1}), 0.0);
}

TEST(DetectorTrainingTest, UprightCropRotatesTheLongAxisToVertical) {
  // A horizontal bright bar 20 x 6 px centred at (50, 40).
  cv::Mat img(80, 100, CV_8UC1, cv::Scalar(20));
  cv::rectangle(img, cv::Rect(40, 37, 20, 6), cv::Scalar(240), cv::FILLED);
  cv::Mat crop;
  ExtractUprightCrop(img, {50, 40}, 0.0, 1.0, false, 16, 32, 4, &crop);
  ASSERT_EQ(crop.cols, 24);
  ASSERT_EQ(crop.rows, 40);
  // The bar is now vertical: 6 px wide (x 9..14), 20 px long (y 10..29).
  for (int y = 0; y < crop.rows; ++y)
    for (int x = 0; x < crop.cols; ++x) {
      const bool inside = x >= 9 && x < 15 && y >= 10 && y < 30;
      const bool edge = x == 8 || x == 15 || y == 9 || y == 30;
      if (!edge) {
        EXPECT_EQ(crop.at<uint8_t>(y, x) > 128, inside) << x << "," << y;
      }
    }
  // Outside the image the crop holds 127.
  ExtractUprightCrop(img, {2, 2}, 0.0, 1.0, false, 16, 32, 4, &crop);
  EXPECT_EQ(crop.at<uint8_t>(0, 0), 127);
}

TEST(DetectorTrainingTest, UprightCropDirectionPointsUp) {
  // A bright dot 8 px along the direction from the centre ends up 8 px above
  // the crop centre (continuous coordinates, pixel centres at +0.5).
  for (double dir : {0.0, M_PI / 2, M_PI, -M_PI / 2, 0.7}) {
    cv::Mat img(100, 100, CV_8UC1, cv::Scalar(0));
    const cv::Point2d c(50, 50), tip = c + 8.0 * cv::Point2d(std::cos(dir), std::sin(dir));
    // 2x2 dot centred on the continuous point `tip`.
    const int tx = static_cast<int>(std::lround(tip.x)), ty = static_cast<int>(std::lround(tip.y));
    img(cv::Rect(tx - 1, ty - 1, 2, 2)).setTo(255);
    const cv::Point2d dot(tx, ty);  // its centre
    cv::Mat crop;
    ExtractUprightCrop(img, c, dir, 1.0, false, 16, 32, 0, &crop);
    const cv::Moments m = cv::moments(crop);
    const cv::Point2d centroid(m.m10 / m.m00 + 0.5, m.m01 / m.m00 + 0.5);
    // Expected: (8, 16) + rotation of (dot - c) with the direction mapped to up.
    const cv::Point2d d = dot - c, a(std::cos(dir), std::sin(dir)), n(-a.y, a.x);
    const cv::Point2d expected(8 + d.dot(n), 16 - d.dot(a));
    EXPECT_NEAR(centroid.x, expected.x, 0.25) << dir;
    EXPECT_NEAR(centroid.y, expected.y, 0.25) << dir;
    EXPECT_NEAR(expected.y, 8, 0.8);
  }
}

TEST(DetectorTrainingTest, TwoTrainingsGiveIdenticalModelBytes) {
  const auto dir = testing::SharedDataPath("data/drone_vehicles");
  if (!dir) GTEST_SKIP() << "../shared/data/drone_vehicles not found";
  DetectorTrainingOptions o;
  o.drone_dir = *dir;
  o.max_images = 30;
  o.negatives_per_image = 10;
  o.hard_negative_rounds = 1;
  o.mining_num_weak = 4;
  BoostOptions b;
  b.num_weak = 8;
  DetectorTrainingReport r1, r2;
  const std::string m1 = FormatDetectorModel(TrainDetector(o, b, ChannelOptions{}, &r1));
  const std::string m2 = FormatDetectorModel(TrainDetector(o, b, ChannelOptions{}, &r2));
  EXPECT_EQ(m1, m2);
  EXPECT_GT(r1.train_positives, 0);
  EXPECT_GT(r1.holdout_positives, 0);
  EXPECT_EQ(r1.holdout_images, 6);
  // Even 8 trees separate vehicles from random background clearly.
  EXPECT_GT(r1.holdout_auc, 0.85);
}

TEST(DetectorTrainingTest, BadInputsAreErrors) {
  DetectorTrainingOptions o;
  EXPECT_THROW(o.Check(), Error);  // no source
  o.drone_dir = "/nonexistent";
  DetectorTrainingReport r;
  EXPECT_THROW(TrainDetector(o, BoostOptions{}, ChannelOptions{}, &r), Error);
  o.drone_dir.clear();
  o.gt_video = "x.mp4";
  EXPECT_THROW(o.Check(), Error);  // no gt
}

}  // namespace
}  // namespace aerostack

namespace aerostack {
namespace {

// The shipped model (models/README.md) against the current channel code: on
// every 25th drone image, upright vehicle crops must outscore background
// crops. Guards against changing the features without retraining the model.
TEST(DetectorTrainingTest, ShippedModelSeparatesDroneVehiclesFromBackground) {
  const auto dir = testing::SharedDataPath("data/drone_vehicles");
  if (!dir) GTEST_SKIP() << "../shared/data/drone_vehicles not found";
  const DetectorModel model = LoadDetectorModel(DefaultDetectorModelPath());
  EXPECT_EQ(model.trees.num_trees(), 256);
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(*dir + "/images")) {
    names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::vector<double> scores;
  std::vector<int> labels;
  std::mt19937 rng(12);
  ChannelScratch scratch;
  ChannelImage ch;
  cv::Mat crop;
  auto score = [&](const cv::Mat& img, cv::Point2d c, double dir) {
    ExtractUprightCrop(img, c, dir, 1.0, false, 16, 32, 8, &crop);
    ComputeChannels(model.channels, crop, &scratch, &ch);
    const auto offsets = WindowFeatureOffsets(model.channels, 16, 32, ch.cells_w, ch.cells_h);
    return model.trees.Score(ch.data.data() + 4 * ch.cells_w + 4, offsets.data());
  };
  for (size_t i = 0; i < names.size(); i += 25) {
    const cv::Mat full = cv::imread(*dir + "/images/" + names[i] + ".jpg", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(full.empty());
    cv::Mat img;
    cv::resize(full, img, cv::Size(), 1.0 / 6, 1.0 / 6, cv::INTER_AREA);
    std::ifstream in(*dir + "/labels/" + names[i] + ".txt");
    std::vector<Box> boxes;
    int cls;
    double cx, cy, w, h;
    while (in >> cls >> cx >> cy >> w >> h) {
      const Box b{(cx - w / 2) * img.cols, (cy - h / 2) * img.rows, w * img.cols, h * img.rows};
      boxes.push_back(b);
      if (std::max(b.w, b.h) < 1.4 * std::min(b.w, b.h) || b.x < 1 || b.y < 1 ||
          b.right() > img.cols - 1 || b.bottom() > img.rows - 1) {
        continue;
      }
      scores.push_back(score(img, b.center(), b.w > b.h ? 0.0 : M_PI / 2));
      labels.push_back(1);
    }
    for (int k = 0; k < 20; ++k) {
      const cv::Point2d c(rng() % img.cols, rng() % img.rows);
      const Box around{c.x - 8, c.y - 8, 16, 16};
      bool clear = true;
      for (const Box& b : boxes) clear &= IntersectionArea(around, b) == 0;
      if (!clear) continue;
      scores.push_back(score(img, c, (rng() % 360) * M_PI / 180));
      labels.push_back(-1);
    }
  }
  ASSERT_GT(std::count(labels.begin(), labels.end(), 1), 50);
  EXPECT_GT(RocAuc(scores, labels), 0.98);
}

}  // namespace
}  // namespace aerostack
