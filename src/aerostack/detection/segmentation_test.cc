#include "aerostack/detection/segmentation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {
namespace {

SearchPatch PatchFrom(const cv::Mat& image) {
  SearchPatch patch;
  patch.image = image;
  return patch;
}

cv::Mat SmoothTexture(cv::Size size, unsigned seed, double mean, double amplitude) {
  cv::Mat noise(size, CV_32FC1);
  cv::RNG(seed).fill(noise, cv::RNG::NORMAL, 0, 1);
  cv::GaussianBlur(noise, noise, {0, 0}, 1.5);
  cv::Mat out;
  noise.convertTo(out, CV_8U, amplitude / 0.2, mean);  // blurred sigma ~0.19
  return out;
}

// Usable pixels from the definition: valid, and every pixel of the
// (2r+1)^2 square around it that lies inside the patch is valid.
cv::Mat ReferenceMask(const cv::Mat& valid, int r) {
  cv::Mat mask(valid.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < valid.rows; ++y) {
    for (int x = 0; x < valid.cols; ++x) {
      bool ok = true;
      for (int dy = -r; dy <= r && ok; ++dy) {
        for (int dx = -r; dx <= r && ok; ++dx) {
          const int yy = y + dy, xx = x + dx;
          if (yy < 0 || xx < 0 || yy >= valid.rows || xx >= valid.cols) continue;
          ok = valid.at<uint8_t>(yy, xx) != 0;
        }
      }
      mask.at<uint8_t>(y, x) = ok ? 255 : 0;
    }
  }
  return mask;
}

TEST(Segmentation, QuantileThresholdMatchesSortedOracle) {
  for (GradientOperator op :
       {GradientOperator::kSobel, GradientOperator::kLbp, GradientOperator::kClbp}) {
    for (const double q_option : {0.15, 0.05, 0.4}) {
      // The fraction holds at the reference GSD and coarser, and shrinks
      // with a finer GSD; reference 0 keeps it fixed.
      for (const auto& [gsd, reference] : std::vector<std::pair<double, double>>{
               {0.3, 0.3}, {0.2, 0.3}, {0.45, 0.3}, {0.2, 0.0}}) {
        SegmentationOptions o;
        o.gradient.op = op;
        o.foreground_quantile = q_option;
        o.gsd_m_per_px = gsd;
        o.quantile_reference_gsd_m = reference;
        const double q = reference > 0 ? q_option * std::min(1.0, gsd / reference) : q_option;
        SearchPatch patch = PatchFrom(SmoothTexture({37, 53}, 3, 120, 25));
        // Invalid wedge in one corner, filled with 127 as ROI extraction does.
        patch.valid = cv::Mat(patch.image.size(), CV_8UC1, cv::Scalar(255));
        for (int y = 0; y < patch.image.rows; ++y) {
          for (int x = 0; x < patch.image.cols; ++x) {
            if (x + 2 * y < 30) {
              patch.valid.at<uint8_t>(y, x) = 0;
              patch.image.at<uint8_t>(y, x) = 127;
            }
          }
        }
        cv::Mat magnitude;
        ComputeGradientMagnitude(o.gradient, patch.image, &magnitude);
        const cv::Mat mask = ReferenceMask(patch.valid, o.gradient.SupportRadius());
        std::vector<float> values;
        for (int y = 0; y < mask.rows; ++y)
          for (int x = 0; x < mask.cols; ++x)
            if (mask.at<uint8_t>(y, x)) values.push_back(magnitude.at<float>(y, x));
        std::sort(values.begin(), values.end());
        const size_t n = values.size();
        const size_t k = static_cast<size_t>(std::ceil((1 - q) * n - 1e-9)) - 1;
        const float threshold = values[k];
        cv::Mat foreground;
        SegmentForeground(o, patch, &foreground);
        int expected_count = 0, mismatches = 0;
        for (int y = 0; y < mask.rows; ++y) {
          for (int x = 0; x < mask.cols; ++x) {
            const bool expected = mask.at<uint8_t>(y, x) && magnitude.at<float>(y, x) > threshold;
            expected_count += expected;
            mismatches += expected != (foreground.at<uint8_t>(y, x) == 255);
          }
        }
        EXPECT_EQ(mismatches, 0) << ToString(op) << " q=" << q << " gsd " << gsd;
        // Never more than q of the usable pixels.
        EXPECT_LE(expected_count, static_cast<int>(std::floor(q * n + 1e-9)));
        if (op == GradientOperator::kSobel) {
          // Sobel magnitudes of a smooth texture are (almost) all distinct, so
          // the count is (nearly) exactly n - ceil((1 - q) n).
          EXPECT_GE(expected_count, static_cast<int>(n - k - 1) - 3);
        }
      }
    }
  }
}

TEST(Segmentation, InvalidPixelsNeverForeground) {
  SegmentationOptions o;
  SearchPatch patch = PatchFrom(SmoothTexture({60, 40}, 4, 120, 5));
  patch.valid = cv::Mat(patch.image.size(), CV_8UC1, cv::Scalar(255));
  // Strong random noise under the invalid half: it must not pull the
  // threshold up nor appear as foreground.
  cv::Mat noisy(40, 30, CV_8UC1);
  cv::RNG(1).fill(noisy, cv::RNG::UNIFORM, 0, 256);
  noisy.copyTo(patch.image.colRange(30, 60));
  patch.valid.colRange(30, 60).setTo(0);
  cv::Mat foreground;
  SegmentForeground(o, patch, &foreground);
  EXPECT_EQ(cv::countNonZero(foreground.colRange(28, 60)), 0);
  EXPECT_GT(cv::countNonZero(foreground.colRange(0, 28)), 0);
}

// Flat patch with solid rectangles. With Sobel, a w x h rectangle gives a
// ring of nonzero magnitude one pixel inside and one outside its border: the
// blob box is (w+2) x (h+2) and the ring area is 4 (w + h).
class BlobFilterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    image_ = cv::Mat(100, 100, CV_8UC1, cv::Scalar(100));
    // The 3x3 cross closing then fills the four concave corners of the ring's
    // hole: area 4 (w + h) + 4 when the hole is at least 2 x 2.
    image_(cv::Rect(10, 10, 6, 12)).setTo(200);  // A: box 8 x 14, area 76
    image_(cv::Rect(60, 10, 2, 2)).setTo(200);   // B: box 4 x 4, area 16
    image_(cv::Rect(40, 40, 6, 40)).setTo(30);   // C: box 8 x 42, area 188
    options_.gradient.op = GradientOperator::kSobel;
    options_.closing_shape = ClosingShape::kCross;  // the areas above assume it
    options_.closing_size_px = 3;
    options_.gsd_m_per_px = 1.0;
    options_.min_area_m2 = 20;
    options_.min_short_side_m = 5;
    options_.min_long_side_m = 10;
    options_.max_long_side_m = 30;
  }
  std::vector<Blob> Blobs(const std::string& source = "roi") const {
    SearchPatch patch = PatchFrom(image_);
    patch.source = source;
    std::vector<Blob> blobs;
    SegmentBlobs(options_, patch, &blobs);
    return blobs;
  }
  cv::Mat image_;
  SegmentationOptions options_;
};

TEST_F(BlobFilterTest, KeepsOnlyBlobsWithinTheLimits) {
  const std::vector<Blob> blobs = Blobs();
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].box, (Box{9, 9, 8, 14}));
  EXPECT_EQ(blobs[0].area_px, 76);
  // The box holds only this blob's ring and zero-magnitude pixels.
  cv::Mat magnitude;
  ComputeGradientMagnitude(options_.gradient, image_, &magnitude);
  const double ring_sum = cv::sum(magnitude(cv::Rect(9, 9, 8, 14)))[0];
  EXPECT_NEAR(blobs[0].mean_magnitude, ring_sum / 76, 1e-3);
}

TEST_F(BlobFilterTest, LimitsAreInclusive) {
  options_.max_long_side_m = 42;
  std::vector<Blob> blobs = Blobs();
  ASSERT_EQ(blobs.size(), 2u);
  EXPECT_EQ(blobs[1].box, (Box{39, 39, 8, 42}));
  EXPECT_EQ(blobs[1].area_px, 188);
  options_.max_long_side_m = 41.9;
  options_.min_short_side_m = 8;
  EXPECT_EQ(Blobs().size(), 1u);
  options_.min_short_side_m = 8.1;
  EXPECT_EQ(Blobs().size(), 0u);
}

TEST_F(BlobFilterTest, AspectLimitAppliesToStackedPatchesOnly) {
  // A is 8 x 14 (1.75:1), C is 8 x 42 (5.25:1).
  options_.max_long_side_m = 42;
  options_.max_stack_aspect_ratio = 4;
  EXPECT_EQ(Blobs("roi").size(), 2u);
  const std::vector<Blob> stacked = Blobs("stack");
  ASSERT_EQ(stacked.size(), 1u);
  EXPECT_EQ(stacked[0].box, (Box{9, 9, 8, 14}));
  options_.max_stack_aspect_ratio = 5.25;  // inclusive
  EXPECT_EQ(Blobs("stack").size(), 2u);
  options_.max_stack_aspect_ratio = 0;  // no limit
  EXPECT_EQ(Blobs("stack").size(), 2u);
}

TEST_F(BlobFilterTest, InsetRecoversTheRectangle) {
  // The Sobel ring lies one pixel on each side of the step, so a 1 px inset
  // gives back the drawn rectangle; the filter still sees the raw blob.
  options_.box_inset_px = 1.0;
  std::vector<Blob> blobs = Blobs();
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].box, (Box{10, 10, 6, 12}));
  options_.box_inset_px = 5.0;  // 8 px wide: limited to 3.5 so one pixel is left
  blobs = Blobs();
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].box, (Box{12.5, 14, 1, 4}));
}

TEST_F(BlobFilterTest, SizesConvertWithTheGsd) {
  // At 0.5 m/px blob A is 4 m x 7 m with 19 m^2.
  options_.gsd_m_per_px = 0.5;
  options_.min_area_m2 = 19;
  options_.min_short_side_m = 4;
  options_.min_long_side_m = 7;
  options_.max_long_side_m = 7;
  ASSERT_EQ(Blobs().size(), 1u);
  options_.min_area_m2 = 19.1;
  EXPECT_EQ(Blobs().size(), 0u);
  options_.min_area_m2 = 19;
  options_.max_long_side_m = 6.9;
  EXPECT_EQ(Blobs().size(), 0u);
}

// A motion-ROI-like patch (upright, 0.3 m/px) with vehicles of 10 x 20 px
// (3 m x 6 m) on a weakly textured road.
struct SyntheticRoi {
  SearchPatch patch;
  std::vector<Box> vehicles;
};

SyntheticRoi MakeSyntheticRoi(unsigned seed, const std::vector<std::pair<cv::Rect, int>>& cars,
                              cv::Size size) {
  SyntheticRoi roi;
  roi.patch.image = SmoothTexture(size, seed, 110, 6);
  for (const auto& [rect, grey] : cars) {
    roi.patch.image(rect).setTo(grey);
    // Windshield: a darker band across the front third.
    roi.patch.image(cv::Rect(rect.x + 1, rect.y + rect.height / 4, rect.width - 2, 3))
        .setTo(grey / 2);
    roi.vehicles.push_back(
        Box{double(rect.x), double(rect.y), double(rect.width), double(rect.height)});
  }
  return roi;
}

double BestIoU(const Box& truth, const std::vector<ScoredBox>& boxes) {
  double best = 0;
  for (const ScoredBox& b : boxes) best = std::max(best, IoU(truth, b.box));
  return best;
}

TEST(Segmentation, FindsDrawnVehiclesWithEveryOperator) {
  const std::vector<SyntheticRoi> rois = {
      MakeSyntheticRoi(1, {{cv::Rect(7, 18, 10, 20), 210}}, {24, 56}),
      MakeSyntheticRoi(2, {{cv::Rect(7, 18, 10, 20), 35}}, {24, 56}),
      MakeSyntheticRoi(3, {{cv::Rect(6, 10, 10, 20), 200}, {cv::Rect(8, 50, 11, 22), 30}},
                       {26, 90})};
  for (GradientOperator op :
       {GradientOperator::kLbp, GradientOperator::kSobel, GradientOperator::kClbp}) {
    SegmentationOptions o;
    o.gradient.op = op;
    // The operators are compared with the small closing, which adds nothing
    // of its own to the blob outline.
    o.closing_shape = ClosingShape::kCross;
    o.closing_size_px = 3;
    const Segmenter segmenter(o);
    EXPECT_EQ(segmenter.method_name(), "segmentation");
    for (size_t i = 0; i < rois.size(); ++i) {
      std::vector<ScoredBox> boxes;
      segmenter.Detect(rois[i].patch, &boxes);
      for (const Box& truth : rois[i].vehicles) {
        // LBP and CLBP ignore the weak road texture; Sobel answers to it and
        // may merge texture into the vehicle blob, so for it only the
        // evaluation's TP criterion (IoU >= 0.1) is required.
        const double min_iou = op == GradientOperator::kSobel ? 0.1 : 0.5;
        EXPECT_GE(BestIoU(truth, boxes), min_iou) << ToString(op) << " roi " << i;
      }
      EXPECT_LE(boxes.size(), rois[i].vehicles.size() + 1) << ToString(op) << " roi " << i;
      for (const ScoredBox& b : boxes) EXPECT_EQ(b.score, 1.0);
    }
  }
}

// A car whose roof has the road's grey shows only its front and rear as
// gradient: two outlines 8 px apart, whose CLBP rings (2 px each side) leave
// a 4 px gap. The default 7x7 closing bridges it: one detection of the whole
// car (its box is the ring's: 2 px larger on each side, IoU 220 / 364 = 0.60);
// a 3x3 cross bridges 2 px and leaves two halves.
TEST(Segmentation, DefaultClosingJoinsTheHalvesOfACar) {
  SyntheticRoi roi = MakeSyntheticRoi(4, {}, {24, 56});
  roi.patch.image(cv::Rect(7, 18, 10, 7)).setTo(200);
  roi.patch.image(cv::Rect(7, 33, 10, 7)).setTo(200);
  const Box car{7, 18, 10, 22};
  SegmentationOptions o;
  std::vector<ScoredBox> boxes;
  Segmenter(o).Detect(roi.patch, &boxes);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_GE(IoU(car, boxes[0].box), 0.55);
  o.closing_shape = ClosingShape::kCross;
  o.closing_size_px = 3;
  boxes.clear();
  Segmenter(o).Detect(roi.patch, &boxes);
  EXPECT_EQ(boxes.size(), 2u);
  for (const ScoredBox& b : boxes) EXPECT_LT(IoU(car, b.box), 0.45);
}

// Two cars (3 x 6 m at 0.3 m/px) beside each other and two queued one behind
// the other, their CLBP rings 4 px apart: the 7x7 closing joins each pair
// into one blob. The split closes each oversized blob's own foreground
// with 3x3 and gives one box per car; a bus (3.3 x 15 m), whose outline is
// one ring, stays one box (a car's two halves: DefaultClosingJoinsTheHalvesOfACar).
TEST(Segmentation, SplitGivesOneBoxPerCarOfAJoinedPair) {
  struct Case {
    std::vector<std::pair<cv::Rect, int>> vehicles;
    cv::Size size;
  };
  const std::vector<Case> pairs = {
      {{{cv::Rect(6, 14, 10, 20), 210}, {cv::Rect(24, 14, 10, 20), 200}}, {40, 48}},
      {{{cv::Rect(7, 8, 10, 20), 200}, {cv::Rect(7, 36, 10, 20), 215}}, {32, 64}},
  };
  for (size_t i = 0; i < pairs.size(); ++i) {
    const SyntheticRoi roi = MakeSyntheticRoi(20 + i, pairs[i].vehicles, pairs[i].size);
    SegmentationOptions o;
    o.split_closing_px = 0;
    std::vector<ScoredBox> joined;
    Segmenter(o).Detect(roi.patch, &joined);
    ASSERT_EQ(joined.size(), 1u) << "pair " << i;
    for (const Box& car : roi.vehicles) EXPECT_LT(IoU(car, joined[0].box), 0.5) << "pair " << i;
    std::vector<ScoredBox> split;
    Segmenter(SegmentationOptions()).Detect(roi.patch, &split);
    ASSERT_EQ(split.size(), 2u) << "pair " << i;
    for (const Box& car : roi.vehicles) EXPECT_GE(BestIoU(car, split), 0.55) << "pair " << i;
  }
  const SyntheticRoi bus = MakeSyntheticRoi(30, {{cv::Rect(7, 10, 11, 50), 200}}, {26, 72});
  std::vector<ScoredBox> boxes;
  Segmenter(SegmentationOptions()).Detect(bus.patch, &boxes);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_GE(IoU(bus.vehicles[0], boxes[0].box), 0.6);
}

TEST(Segmentation, BlankPatchGivesNoBlobs) {
  SegmentationOptions o;
  const Segmenter segmenter(o);
  std::vector<ScoredBox> boxes;
  segmenter.Detect(PatchFrom(cv::Mat(30, 30, CV_8UC1, cv::Scalar(80))), &boxes);
  EXPECT_TRUE(boxes.empty());
  SearchPatch all_invalid = PatchFrom(cv::Mat(30, 30, CV_8UC1, cv::Scalar(127)));
  all_invalid.valid = cv::Mat(30, 30, CV_8UC1, cv::Scalar(0));
  segmenter.Detect(all_invalid, &boxes);
  EXPECT_TRUE(boxes.empty());
}

TEST(Segmentation, ConcurrentDetectMatchesSerial) {
  SegmentationOptions o;
  const Segmenter segmenter(o);
  std::vector<SyntheticRoi> rois;
  for (unsigned i = 0; i < 8; ++i) {
    rois.push_back(MakeSyntheticRoi(10 + i, {{cv::Rect(5 + i % 3, 12 + i, 10, 20), 40 + 20 * i}},
                                    {22 + int(i), 50 + 3 * int(i)}));
  }
  std::vector<std::vector<ScoredBox>> serial(rois.size()), parallel(rois.size());
  for (size_t i = 0; i < rois.size(); ++i) segmenter.Detect(rois[i].patch, &serial[i]);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 20; ++rep) {
        for (size_t i = t; i < rois.size(); i += 4) {
          std::vector<ScoredBox> boxes;
          segmenter.Detect(rois[i].patch, &boxes);
          if (rep == 0) parallel[i] = boxes;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (size_t i = 0; i < rois.size(); ++i) {
    ASSERT_EQ(serial[i].size(), parallel[i].size());
    for (size_t j = 0; j < serial[i].size(); ++j) EXPECT_EQ(serial[i][j].box, parallel[i][j].box);
  }
}

TEST(Segmentation, OptionsRoundTripAndRejectAbsurdValues) {
  SegmentationOptions o;
  EXPECT_NO_THROW(o.Check());
  OptionSet set(SegmentationOptions::kSection);
  o.DescribeFields(&set);
  set.SetFromText("closing_shape", "ellipse");
  EXPECT_EQ(o.closing_shape, ClosingShape::kEllipse);
  set.SetFromText("gradient", "clbp");
  EXPECT_EQ(o.gradient.op, GradientOperator::kClbp);
  EXPECT_THROW(set.SetFromText("foreground_quantile", "1.5"), Error);
  EXPECT_THROW(set.SetFromText("closing_shape", "disk"), Error);
  o = SegmentationOptions();
  o.closing_size_px = 4;
  EXPECT_THROW(o.Check(), Error);
  EXPECT_THROW(Segmenter{o}, Error);
  o = SegmentationOptions();
  o.min_long_side_m = 0.5;
  EXPECT_THROW(o.Check(), Error);
  o = SegmentationOptions();
  o.max_long_side_m = 1.0;
  EXPECT_THROW(o.Check(), Error);
  o = SegmentationOptions();
  o.gsd_m_per_px = 0;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace aerostack
