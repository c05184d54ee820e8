#include "aerostack/registration/corner_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace aerostack {
namespace {

// Smoothed random texture: many corners of all strengths.
cv::Mat Texture(cv::Size size, int seed) {
  cv::Mat noise(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 1.5);
  cv::normalize(smooth, smooth, 0, 255, cv::NORM_MINMAX);
  return smooth;
}

// Independent oracle of the Harris response and Förstner roundness with
// OpenCV's Sobel and an unnormalised 3x3 box filter.
void OracleResponse(const cv::Mat& gray, double k, cv::Mat* response, cv::Mat* roundness) {
  cv::Mat gx, gy;
  cv::Sobel(gray, gx, CV_64F, 1, 0, 3);
  cv::Sobel(gray, gy, CV_64F, 0, 1, 3);
  cv::Mat xx, xy, yy;
  cv::boxFilter(gx.mul(gx), xx, CV_64F, cv::Size(3, 3), cv::Point(-1, -1), false);
  cv::boxFilter(gx.mul(gy), xy, CV_64F, cv::Size(3, 3), cv::Point(-1, -1), false);
  cv::boxFilter(gy.mul(gy), yy, CV_64F, cv::Size(3, 3), cv::Point(-1, -1), false);
  cv::Mat det = xx.mul(yy) - xy.mul(xy);
  cv::Mat tr = xx + yy;
  *response = det - k * tr.mul(tr);
  *roundness = 4 * det / (tr.mul(tr) + 1e-12);
}

TEST(CornerDetectorTest, SelectionKeepsDistancesThresholdAndCellMaxima) {
  RegistrationOptions options;
  const cv::Mat gray = Texture({320, 240}, 7);
  std::vector<cv::Point2f> existing = {{100.f, 100.f}, {200.5f, 50.25f}, {33.f, 170.f}};
  CornerDetector detector(options);
  std::vector<cv::Point2f> corners;
  detector.Detect(gray, existing, 400, &corners, /*refine=*/false);
  ASSERT_EQ(corners.size(), 400u);

  cv::Mat response, roundness;
  OracleResponse(gray, options.harris_k, &response, &roundness);
  double max_response = 0;
  const int b = options.border_px;
  cv::minMaxLoc(response(cv::Rect(b, b, gray.cols - 2 * b, gray.rows - 2 * b)), nullptr,
                &max_response);
  const double md = options.min_distance_px;
  for (size_t i = 0; i < corners.size(); ++i) {
    const cv::Point2f p = corners[i];
    const int x = static_cast<int>(p.x), y = static_cast<int>(p.y);
    EXPECT_GE(x, b);
    EXPECT_LT(x, gray.cols - b);
    const double r = response.at<double>(y, x);
    EXPECT_GE(r, options.quality_level * max_response * (1 - 1e-5));
    EXPECT_GE(roundness.at<double>(y, x), options.min_roundness - 1e-5);
    for (size_t j = i + 1; j < corners.size(); ++j) {
      EXPECT_GE(cv::norm(corners[j] - p), md) << i << " " << j;
    }
    for (const auto& e : existing) EXPECT_GE(cv::norm(e - p), md);
    // Strongest pixel of its cell (ties aside).
    const int cx = x / options.min_distance_px * options.min_distance_px;
    const int cy = y / options.min_distance_px * options.min_distance_px;
    for (int yy = std::max(cy, b); yy < std::min(cy + options.min_distance_px, gray.rows - b); ++yy)
      for (int xx = std::max(cx, b); xx < std::min(cx + options.min_distance_px, gray.cols - b);
           ++xx) {
        if (roundness.at<double>(yy, xx) < options.min_roundness) continue;
        EXPECT_LE(response.at<double>(yy, xx), r * (1 + 1e-5) + 1e-3);
      }
  }
  // Strongest first.
  for (size_t i = 1; i < corners.size(); ++i) {
    EXPECT_GE(response.at<double>(corners[i - 1]) * (1 + 1e-5) + 1e-3,
              response.at<double>(corners[i]));
  }
}

// Scalar oracle of the whole selection, in the detector's float arithmetic
// (Sobel sums, 3x3 tensor sums added row by row, R and q as in the header):
// per cell of side min_distance_px its first strongest pixel with R > 0 and
// q >= min_roundness; cells above quality_level * max R in order of
// decreasing R (ties: lower cell index first), each taken unless within
// min_distance_px of a live track or an earlier corner (brute force).
std::vector<cv::Point2f> OracleSelection(const RegistrationOptions& o, const cv::Mat& gray,
                                         const std::vector<cv::Point2f>& existing, int max_new) {
  const int w = gray.cols, h = gray.rows, b = o.border_px;
  cv::Mat gx(h, w, CV_32F, cv::Scalar(0)), gy(h, w, CV_32F, cv::Scalar(0));
  for (int y = 1; y < h - 1; ++y)
    for (int x = 1; x < w - 1; ++x) {
      auto p = [&](int yy, int xx) { return static_cast<int>(gray.at<uint8_t>(yy, xx)); };
      gx.at<float>(y, x) =
          static_cast<float>((p(y - 1, x + 1) - p(y - 1, x - 1)) + 2 * (p(y, x + 1) - p(y, x - 1)) +
                             (p(y + 1, x + 1) - p(y + 1, x - 1)));
      gy.at<float>(y, x) =
          static_cast<float>((p(y + 1, x - 1) + 2 * p(y + 1, x) + p(y + 1, x + 1)) -
                             (p(y - 1, x - 1) + 2 * p(y - 1, x) + p(y - 1, x + 1)));
    }
  auto hsum = [&](int y, int x, int which) {
    float s = 0.f;
    for (int d = -1; d <= 1; ++d) {
      const float a = gx.at<float>(y, x + d), c = gy.at<float>(y, x + d);
      const float v = which == 0 ? a * a : which == 1 ? a * c : c * c;
      s = d == -1 ? v : s + v;
    }
    return s;
  };
  cv::Mat r(h, w, CV_32F, cv::Scalar(0));
  for (int y = b; y < h - b; ++y)
    for (int x = b; x < w - b; ++x) {
      float t[3];
      for (int k = 0; k < 3; ++k) t[k] = hsum(y - 1, x, k) + hsum(y, x, k) + hsum(y + 1, x, k);
      const float det = t[0] * t[2] - t[1] * t[1];
      const float tr2 = (t[0] + t[2]) * (t[0] + t[2]);
      const float v = det - static_cast<float>(o.harris_k) * tr2;
      r.at<float>(y, x) =
          v > 0.f && 4.f * det >= static_cast<float>(o.min_roundness) * tr2 ? v : 0.f;
    }
  const int cell = o.min_distance_px, cw = (w + cell - 1) / cell, ch = (h + cell - 1) / cell;
  struct Cand {
    float r;
    int cell;
    cv::Point p;
  };
  std::vector<Cand> cands;
  float best = 0.f;
  for (int cy = 0; cy < ch; ++cy)
    for (int cx = 0; cx < cw; ++cx) {
      Cand c{0.f, cy * cw + cx, {}};
      for (int y = cy * cell; y < std::min(h, (cy + 1) * cell); ++y)
        for (int x = cx * cell; x < std::min(w, (cx + 1) * cell); ++x)
          if (r.at<float>(y, x) > c.r) c = {r.at<float>(y, x), c.cell, {x, y}};
      best = std::max(best, c.r);
      cands.push_back(c);
    }
  const float threshold = static_cast<float>(o.quality_level) * best;
  std::erase_if(cands, [&](const Cand& c) { return !(c.r > threshold); });
  std::stable_sort(cands.begin(), cands.end(),
                   [](const Cand& a, const Cand& c) { return a.r > c.r; });
  const float md2 = static_cast<float>(o.min_distance_px * o.min_distance_px);
  auto near = [&](cv::Point2f a, cv::Point2f c) {
    return (a.x - c.x) * (a.x - c.x) + (a.y - c.y) * (a.y - c.y) < md2;
  };
  std::vector<cv::Point2f> out;
  for (const Cand& c : cands) {
    if (static_cast<int>(out.size()) >= max_new) break;
    const cv::Point2f p(static_cast<float>(c.p.x), static_cast<float>(c.p.y));
    bool free = true;
    for (const auto& e : existing) free = free && !near(e, p);
    for (const auto& q : out) free = free && !near(q, p);
    if (free) out.push_back(p);
  }
  return out;
}

// The fused SIMD response, the track prefilter and the radix-sorted greedy
// pass against the scalar brute-force oracle: the same corners in the same
// order, with many live tracks, with a budget that stops the pass early and
// with one that does not, and with equal responses (a repeated pattern).
TEST(CornerDetectorTest, SelectionEqualsScalarBruteForceOracle) {
  RegistrationOptions options;
  cv::Mat tiled;
  cv::repeat(Texture({40, 24}, 5), 8, 8, tiled);
  for (const cv::Mat& gray : {Texture({333, 251}, 11), tiled}) {
    cv::RNG rng(3);
    std::vector<cv::Point2f> existing;
    for (int i = 0; i < 1500; ++i)
      existing.emplace_back(rng.uniform(-3.f, gray.cols + 3.f), rng.uniform(-3.f, gray.rows + 3.f));
    for (int budget : {50, 100000}) {
      CornerDetector detector(options);
      std::vector<cv::Point2f> corners;
      detector.Detect(gray, existing, budget, &corners, /*refine=*/false);
      const std::vector<cv::Point2f> expected = OracleSelection(options, gray, existing, budget);
      ASSERT_GT(expected.size(), 40u);
      EXPECT_EQ(corners, expected) << "budget " << budget << " size " << gray.size();
    }
  }
}

// PrepareResponse computes Detect's response step ahead, with another task
// alongside: the corners are still the oracle's, the task runs once, and a
// preparation serves only the next Detect and only on the image it was made
// for (another image, or the same buffer refilled after that Detect, gets
// its own response).
TEST(CornerDetectorTest, PreparedResponseGivesTheOracleSelection) {
  RegistrationOptions options;
  cv::Mat a = Texture({333, 251}, 11);
  const cv::Mat b = Texture({333, 251}, 12);
  cv::RNG rng(4);
  std::vector<cv::Point2f> existing;
  for (int i = 0; i < 800; ++i)
    existing.emplace_back(rng.uniform(0.f, 333.f), rng.uniform(0.f, 251.f));
  const int budget = 100000;
  CornerDetector detector(options);
  int alongside_runs = 0;
  std::vector<cv::Point2f> corners;

  detector.PrepareResponse(a, [&] { ++alongside_runs; });
  EXPECT_EQ(alongside_runs, 1);
  detector.Detect(a, existing, budget, &corners, /*refine=*/false);
  const std::vector<cv::Point2f> expected_a = OracleSelection(options, a, existing, budget);
  ASSERT_GT(expected_a.size(), 40u);
  EXPECT_EQ(corners, expected_a);

  detector.PrepareResponse(a, [&] { ++alongside_runs; });
  corners.clear();
  detector.Detect(b, existing, budget, &corners, /*refine=*/false);
  EXPECT_EQ(corners, OracleSelection(options, b, existing, budget));

  detector.PrepareResponse(a, [&] { ++alongside_runs; });
  corners.clear();
  detector.Detect(a, existing, budget, &corners, /*refine=*/false);
  EXPECT_EQ(corners, expected_a);
  b.copyTo(a);  // the same buffer, new content
  corners.clear();
  detector.Detect(a, existing, budget, &corners, /*refine=*/false);
  EXPECT_EQ(corners, OracleSelection(options, b, existing, budget));
  EXPECT_EQ(alongside_runs, 3);
}

TEST(CornerDetectorTest, SubpixelCornersOfBlurredSquares) {
  // Squares covering pixels [x0, x0 + 20) have their corners at x0 - 0.5 in
  // OpenCV's pixel-centre coordinates.
  cv::Mat img(200, 300, CV_8UC1, cv::Scalar(40));
  std::vector<cv::Point2d> truth;
  for (int i = 0; i < 3; ++i) {
    const int x0 = 40 + 80 * i, y0 = 60 + 20 * i;
    cv::rectangle(img, cv::Rect(x0, y0, 20, 20), cv::Scalar(200), cv::FILLED);
    for (int dx : {0, 20})
      for (int dy : {0, 20}) truth.emplace_back(x0 + dx - 0.5, y0 + dy - 0.5);
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
  RegistrationOptions options;
  options.min_roundness = 0.0;
  CornerDetector detector(options);
  std::vector<cv::Point2f> corners;
  detector.Detect(img, {}, 100, &corners);
  // The Förstner estimate of a blurred corner in a 5x5 window is biased
  // towards the inside by ~0.2 px per axis, the same in every frame.
  for (const auto& t : truth) {
    double best = 1e9;
    for (const auto& c : corners) best = std::min(best, cv::norm(cv::Point2d(c) - t));
    EXPECT_LT(best, 0.35) << t;
  }
  // Equivariance, which tracking relies on: a subpixel shift of the image
  // shifts every corner by the same amount.
  const cv::Point2d shift(0.4, -0.3);
  cv::Mat moved;
  cv::warpAffine(img, moved, cv::Matx23d(1, 0, shift.x, 0, 1, shift.y), img.size(), cv::INTER_CUBIC,
                 cv::BORDER_REPLICATE);
  std::vector<cv::Point2f> reference, shifted;
  cv::Mat img_cubic;
  cv::warpAffine(img, img_cubic, cv::Matx23d(1, 0, 0, 0, 1, 0), img.size(), cv::INTER_CUBIC,
                 cv::BORDER_REPLICATE);
  detector.Detect(img_cubic, {}, 100, &reference);
  detector.Detect(moved, {}, 100, &shifted);
  int matched = 0;
  for (const auto& r : reference) {
    double best = 1e9;
    for (const auto& c : shifted)
      best = std::min(best, cv::norm(cv::Point2d(c) - cv::Point2d(r) - shift));
    if (best < 0.5) {
      ++matched;
      EXPECT_LT(best, 0.1) << r;
    }
  }
  EXPECT_GE(matched, 12);
}

// A crop's response is the whole image's inside it, so detecting in a crop
// gives the corners of a copy of the crop at the same absolute threshold,
// shifted by the crop's origin; live tracks just outside the crop still keep
// corners away (brute force over all pairs).
TEST(CornerDetectorTest, DetectInACropMatchesACopyOfTheCrop) {
  RegistrationOptions options;
  const cv::Mat gray = Texture({320, 240}, 11);
  CornerDetector whole(options);
  std::vector<cv::Point2f> ignored;
  whole.Detect(gray, {}, 10, &ignored, /*refine=*/false);
  const float threshold = whole.threshold();
  ASSERT_GT(threshold, 0.f);

  const cv::Rect roi(50, 40, 101, 70);
  const std::vector<cv::Point2f> existing = {
      {48.5f, 60.f}, {152.f, 80.5f}, {100.f, 38.f}, {90.f, 75.f}, {300.f, 200.f}};
  CornerDetector crop_detector(options);
  std::vector<cv::Point2f> in_crop;
  crop_detector.DetectIn(gray, roi, threshold, existing, 1000, &in_crop, /*refine=*/false);
  ASSERT_GT(in_crop.size(), 50u);
  EXPECT_EQ(crop_detector.threshold(), threshold);

  const cv::Mat copy = gray(roi).clone();
  const cv::Point2f origin(static_cast<float>(roi.x), static_cast<float>(roi.y));
  std::vector<cv::Point2f> existing_in_copy;
  for (const auto& e : existing) existing_in_copy.push_back(e - origin);
  CornerDetector copy_detector(options);
  std::vector<cv::Point2f> in_copy;
  copy_detector.DetectIn(copy, cv::Rect(0, 0, copy.cols, copy.rows), threshold, existing_in_copy,
                         1000, &in_copy, /*refine=*/false);
  ASSERT_EQ(in_crop.size(), in_copy.size());
  for (size_t i = 0; i < in_crop.size(); ++i) EXPECT_EQ(in_crop[i], in_copy[i] + origin) << i;

  cv::Mat response, roundness;
  OracleResponse(gray, options.harris_k, &response, &roundness);
  const int b = options.border_px;
  for (const cv::Point2f& p : in_crop) {
    EXPECT_GE(p.x, roi.x + b);
    EXPECT_LT(p.x, roi.x + roi.width - b);
    EXPECT_GE(p.y, roi.y + b);
    EXPECT_LT(p.y, roi.y + roi.height - b);
    EXPECT_GE(response.at<double>(p), threshold * (1 - 1e-5));
    for (const auto& e : existing) EXPECT_GE(cv::norm(e - p), options.min_distance_px) << p;
  }
  // An empty crop, or one outside the image, gives nothing.
  std::vector<cv::Point2f> none;
  crop_detector.DetectIn(gray, cv::Rect(400, 10, 50, 50), threshold, {}, 100, &none);
  crop_detector.DetectIn(gray, cv::Rect(10, 10, 0, 50), threshold, {}, 100, &none);
  EXPECT_TRUE(none.empty());
}

TEST(CornerDetectorTest, FlatImageAndTinyImageGiveNoCorners) {
  RegistrationOptions options;
  CornerDetector detector(options);
  std::vector<cv::Point2f> corners;
  detector.Detect(cv::Mat(100, 100, CV_8UC1, cv::Scalar(128)), {}, 50, &corners);
  EXPECT_TRUE(corners.empty());
  // No pixel is border_px or more from every edge.
  const int tiny = 2 * options.border_px;
  detector.Detect(Texture({tiny, tiny}, 3), {}, 50, &corners);
  EXPECT_TRUE(corners.empty());
  // One pixel more each way leaves a 1x1 interior, which may hold a corner;
  // all corners found lie in it.
  detector.Detect(Texture({tiny + 1, tiny + 1}, 3), {}, 50, &corners);
  for (const cv::Point2f& p : corners) {
    EXPECT_EQ(static_cast<int>(p.x), options.border_px);
    EXPECT_EQ(static_cast<int>(p.y), options.border_px);
  }
}

TEST(CornerDetectorTest, RoundnessFilterDropsEdgeLikeCorners) {
  RegistrationOptions loose, strict;
  loose.min_roundness = 0.0;
  strict.min_roundness = 0.9;
  const cv::Mat gray = Texture({200, 200}, 11);
  std::vector<cv::Point2f> a, b;
  CornerDetector(loose).Detect(gray, {}, 100000, &a, false);
  CornerDetector(strict).Detect(gray, {}, 100000, &b, false);
  EXPECT_LT(b.size(), a.size());
  cv::Mat response, roundness;
  OracleResponse(gray, strict.harris_k, &response, &roundness);
  for (const auto& p : b) EXPECT_GE(roundness.at<double>(p), 0.9 - 1e-5);
}

}  // namespace
}  // namespace aerostack
