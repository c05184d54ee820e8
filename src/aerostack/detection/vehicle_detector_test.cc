#include "aerostack/detection/vehicle_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

constexpr int kPad = 8;  // context around a training window, px

// Noise background with bright upright 6x14 "vehicles" (a darker roof stripe).
cv::Mat Background(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(110, 12);
  cv::Mat img(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(g(rng));
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
  return img;
}
void DrawVehicle(cv::Mat* img, cv::Rect body) {
  cv::rectangle(*img, body, cv::Scalar(210), cv::FILLED);
  cv::rectangle(*img,
                cv::Rect(body.x + 1, body.y + body.height / 3, body.width - 2, body.height / 3),
                cv::Scalar(150), cv::FILLED);
}

const Box kObject{5, 9, 6, 14};  // vehicle body inside the 16x32 window

void AddWindow(const cv::Mat& img, int x0, int y0, int label, SampleSet* s) {
  ChannelOptions o;
  ChannelScratch scratch;
  ChannelImage ch;
  ComputeChannels(o, img(cv::Rect(x0 - kPad, y0 - kPad, 16 + 2 * kPad, 32 + 2 * kPad)), &scratch,
                  &ch);
  const auto offsets = WindowFeatureOffsets(o, 16, 32, ch.cells_w, ch.cells_h);
  const float* base = ch.data.data() + (kPad / 2) * ch.cells_w + kPad / 2;
  std::vector<float> x(offsets.size());
  for (size_t f = 0; f < offsets.size(); ++f) x[f] = base[offsets[f]];
  s->Add(x.data(), label);
}

DetectorModel TrainSyntheticModel() {
  std::mt19937 rng(21);
  SampleSet s;
  s.num_features = 1024;
  for (int i = 0; i < 300; ++i) {
    cv::Mat img = Background(64, 80, 100 + i);
    const int jx = static_cast<int>(rng() % 3) - 1, jy = static_cast<int>(rng() % 3) - 1;
    DrawVehicle(&img, cv::Rect(24 + 5 + jx, 24 + 9 + jy, 6, 14));
    AddWindow(img, 24, 24, 1, &s);
    // Negatives: the same image shifted far off the vehicle, and plain noise.
    const int dx[] = {-6, -4, 4, 6, 0, 0, 0, 0, -4, 4}, dy[] = {0, 0, 0, 0, -10, -8, 8, 10, -8, 8};
    AddWindow(img, 24 + dx[i % 10], 24 + dy[i % 10], -1, &s);
    AddWindow(img, 24 + dx[(i + 3) % 10], 24 + dy[(i + 3) % 10], -1, &s);
    cv::Mat bg = Background(64, 80, 5000 + i);
    AddWindow(bg, 8 + static_cast<int>(rng() % 30), 8 + static_cast<int>(rng() % 30), -1, &s);
  }
  BoostOptions bo;
  bo.num_weak = 48;
  DetectorModel m;
  m.object_box = kObject;
  m.trees = TrainRealAdaBoost(bo, s);
  return m;
}

const DetectorModel& Model() {
  static const DetectorModel model = TrainSyntheticModel();
  return model;
}

DetectorOptions SingleScale() {
  DetectorOptions o;
  o.scales = "1";
  return o;
}

// Scene with vehicles whose bodies are at `bodies`.
cv::Mat Scene(const std::vector<cv::Rect>& bodies, int scale = 1) {
  cv::Mat img = Background(160 * scale, 120 * scale, 77);
  for (cv::Rect r : bodies) {
    DrawVehicle(&img, cv::Rect(r.x * scale, r.y * scale, r.width * scale, r.height * scale));
  }
  return img;
}

const std::vector<cv::Rect> kBodies = {{20, 20, 6, 14}, {90, 30, 6, 14}, {60, 80, 6, 14}};

int Matched(const std::vector<ScoredBox>& boxes, const std::vector<cv::Rect>& bodies,
            double scale) {
  int matched = 0;
  for (const cv::Rect& r : bodies) {
    const Box truth{r.x * scale, r.y * scale, r.width * scale, r.height * scale};
    for (const ScoredBox& b : boxes) {
      if (IoU(b.box, truth) > 0.5) {
        ++matched;
        break;
      }
    }
  }
  return matched;
}

TEST(VehicleDetectorTest, FindsEachVehicleOnceAtItsPosition) {
  const VehicleDetector detector(SingleScale(), Model());
  EXPECT_EQ(detector.method_name(), "detector");
  SearchPatch patch;
  patch.image = Scene(kBodies);
  std::vector<ScoredBox> boxes;
  detector.Detect(patch, &boxes);
  EXPECT_EQ(Matched(boxes, kBodies, 1.0), 3);
  EXPECT_EQ(boxes.size(), 3u);
}

TEST(VehicleDetectorTest, NormalisesScaleByTheGsd) {
  // The same scene at 0.15 m/px: vehicles twice as large in pixels.
  DetectorOptions o = SingleScale();
  o.gsd_m_per_px = 0.15;
  const VehicleDetector detector(o, Model());
  SearchPatch patch;
  patch.image = Scene(kBodies, 2);
  std::vector<ScoredBox> boxes;
  detector.Detect(patch, &boxes);
  EXPECT_EQ(Matched(boxes, kBodies, 2.0), 3);
  EXPECT_EQ(boxes.size(), 3u);
}

TEST(VehicleDetectorTest, SkipsWindowsOutsideTheValidArea) {
  const VehicleDetector detector(SingleScale(), Model());
  SearchPatch patch;
  patch.image = Scene(kBodies);
  patch.valid = cv::Mat(patch.image.size(), CV_8UC1, cv::Scalar(255));
  patch.valid(cv::Rect(0, 0, 60, 120)).setTo(0);  // hides the vehicle at x = 20
  std::vector<ScoredBox> boxes;
  detector.Detect(patch, &boxes);
  EXPECT_EQ(Matched(boxes, {kBodies[1], kBodies[2]}, 1.0), 2);
  EXPECT_EQ(Matched(boxes, {kBodies[0]}, 1.0), 0);
}

TEST(VehicleDetectorTest, CascadeDoesNotChangeDetections) {
  DetectorOptions with = SingleScale(), without = SingleScale();
  without.use_cascade = false;
  with.score_threshold = 0.0;
  with.cascade_threshold = -1.0;
  std::vector<ScoredBox> a, b;
  SearchPatch patch;
  patch.image = Scene(kBodies);
  // Threshold 0 > cascade threshold: every window above 0 survives the cascade
  // unless its running sum dipped to -1, which the full sums tell apart.
  VehicleDetector(with, Model()).ScanScale(patch.image, {}, 1.0, 0.0, &a);
  VehicleDetector(without, Model()).ScanScale(patch.image, {}, 1.0, 0.0, &b);
  ASSERT_LE(a.size(), b.size());
  for (const ScoredBox& x : a) {
    bool found = false;
    for (const ScoredBox& y : b) found |= x.box == y.box && x.score == y.score;
    EXPECT_TRUE(found);
  }
}

TEST(VehicleDetectorTest, MultiScaleFindsLargerVehicles) {
  // Vehicles 1.5x larger than the training size at the model GSD.
  const std::vector<cv::Rect> big = {{30, 20, 9, 21}, {100, 60, 9, 21}};
  DetectorOptions o;
  o.scales = "1,0.8,0.666667";
  const VehicleDetector detector(o, Model());
  SearchPatch patch;
  patch.image = Scene(big);
  std::vector<ScoredBox> boxes;
  detector.Detect(patch, &boxes);
  EXPECT_EQ(Matched(boxes, big, 1.0), 2);
}

TEST(VehicleDetectorTest, DefaultScalesFitTwiceTheTrainingSize) {
  // A van- or bus-sized body, 2x the training size at the model GSD: only
  // the default's coarsest scale (0.5) gives a box that fits it (IoU > 0.8;
  // the 0.7 scale's box has IoU 0.51), and that box scores best.
  const cv::Rect body{30, 20, 12, 28};
  const VehicleDetector detector(DetectorOptions{}, Model());
  SearchPatch patch;
  patch.image = Scene({body});
  std::vector<ScoredBox> boxes;
  detector.Detect(patch, &boxes);
  ASSERT_FALSE(boxes.empty());
  const auto best = std::max_element(boxes.begin(), boxes.end(),
                                     [](const ScoredBox& a, const ScoredBox& b) { return a.score < b.score; });
  EXPECT_GT(IoU(best->box, Box{30, 20, 12, 28}), 0.8);
}

TEST(VehicleDetectorTest, TightPatchSmallerThanTheWindowIsPadded) {
  // A 14x28 patch around one vehicle: smaller than the 16x32 window.
  const cv::Mat scene = Scene(kBodies);
  SearchPatch patch;
  patch.image = scene(cv::Rect(16, 13, 14, 28)).clone();
  const VehicleDetector detector(SingleScale(), Model());
  std::vector<ScoredBox> boxes;
  detector.Detect(patch, &boxes);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_GT(IoU(boxes[0].box, Box{4, 7, 6, 14}), 0.5);  // body at (20, 20) - (16, 13)
}

TEST(VehicleDetectorTest, NmsMatchesBruteForce) {
  std::mt19937 rng(3);
  std::vector<ScoredBox> boxes;
  for (int i = 0; i < 60; ++i) {
    boxes.push_back({Box{double(rng() % 50), double(rng() % 50), 10, 20},
                     std::uniform_real_distribution<double>(0, 1)(rng)});
  }
  std::vector<ScoredBox> kept = boxes;
  NonMaximumSuppression(0.3, &kept);
  // Oracle: a box survives iff no better box that survived overlaps it.
  std::vector<ScoredBox> sorted = boxes;
  std::sort(sorted.begin(), sorted.end(),
            [](const ScoredBox& a, const ScoredBox& b) { return a.score > b.score; });
  std::vector<ScoredBox> expected;
  for (const auto& b : sorted) {
    bool ok = true;
    for (const auto& k : expected) ok &= IoU(b.box, k.box) <= 0.3;
    if (ok) expected.push_back(b);
  }
  ASSERT_EQ(kept.size(), expected.size());
  for (size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(kept[i].box, expected[i].box);
}

TEST(VehicleDetectorTest, BadOptionsAreErrors) {
  DetectorOptions o;
  o.scales = "1,abc";
  EXPECT_THROW(o.Check(), Error);
  o.scales = "";
  EXPECT_THROW(o.Check(), Error);
  o.scales = "1,0";
  EXPECT_THROW(o.Check(), Error);
  o = DetectorOptions{};
  o.cascade_threshold = o.score_threshold;  // would drop windows scoring above the threshold
  EXPECT_THROW(o.Check(), Error);
  o.use_cascade = false;
  EXPECT_NO_THROW(o.Check());
  o = DetectorOptions{};
  o.model_path = "/nonexistent/model";
  EXPECT_THROW(VehicleDetector{o}, Error);
}

}  // namespace
}  // namespace aerostack
