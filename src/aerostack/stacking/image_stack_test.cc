#include "aerostack/stacking/image_stack.h"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#if defined(__unix__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace aerostack {
namespace {

cv::Mat RandomLayer(std::mt19937* rng, int w, int l) {
  cv::Mat m(l, w, CV_8UC1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int r = 0; r < l; ++r) {
    for (int c = 0; c < w; ++c) m.at<uint8_t>(r, c) = static_cast<uint8_t>(byte(*rng));
  }
  return m;
}

// Per-pixel oracles over an explicit list of layers.
cv::Mat OracleMedian(const std::deque<cv::Mat>& layers) {
  cv::Mat out(layers.front().size(), CV_8UC1);
  std::vector<uint8_t> v;
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      v.clear();
      for (const cv::Mat& m : layers) v.push_back(m.at<uint8_t>(r, c));
      std::nth_element(v.begin(), v.begin() + (v.size() - 1) / 2, v.end());
      out.at<uint8_t>(r, c) = v[(v.size() - 1) / 2];
    }
  }
  return out;
}

cv::Mat OracleMean(const std::deque<cv::Mat>& layers) {
  cv::Mat out(layers.front().size(), CV_8UC1);
  const unsigned h = static_cast<unsigned>(layers.size());
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      unsigned sum = 0;
      for (const cv::Mat& m : layers) sum += m.at<uint8_t>(r, c);
      out.at<uint8_t>(r, c) = static_cast<uint8_t>((sum + h / 2) / h);
    }
  }
  return out;
}

bool Equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && cv::countNonZero(a != b) == 0;
}

TEST(ImageStackTest, ArrangementNamesRoundTrip) {
  for (StackArrangement a : {StackArrangement::kAccumulation, StackArrangement::kCircularMean,
                             StackArrangement::kCircularMedian}) {
    StackArrangement parsed{};
    ASSERT_TRUE(FromString(ToString(a), &parsed));
    EXPECT_EQ(parsed, a);
  }
  StackArrangement parsed{};
  EXPECT_FALSE(FromString("off", &parsed));
}

// Median and mean over the last H layers, and the accumulation mean over all,
// while the buffer fills and wraps; Stacked() is called on some frames only,
// so both the one-pass and the full median paths run.
TEST(ImageStackTest, StackedImagesEqualOraclesOverTheBuffer) {
  const int w = 23, l = 31;
  for (int H : {1, 4, 7, 50}) {
    std::mt19937 rng(17 + H);
    ImageStack median(StackArrangement::kCircularMedian, w, l, H);
    ImageStack mean(StackArrangement::kCircularMean, w, l, H);
    ImageStack accumulation(StackArrangement::kAccumulation, w, l, H);
    std::deque<cv::Mat> window, all;
    for (int t = 0; t < 2 * H + 9; ++t) {
      const cv::Mat layer = RandomLayer(&rng, w, l);
      median.AddUprightLayer(layer, cv::Mat());
      mean.AddUprightLayer(layer, cv::Mat());
      accumulation.AddUprightLayer(layer, cv::Mat());
      window.push_back(layer);
      all.push_back(layer);
      if (static_cast<int>(window.size()) > H) window.pop_front();
      ASSERT_EQ(median.height(), static_cast<int>(window.size()));
      ASSERT_EQ(accumulation.height(), static_cast<int>(all.size()));
      if (t % 5 == 3) continue;  // skip a frame: next median takes the full path
      ASSERT_TRUE(Equal(median.Stacked(), OracleMedian(window))) << "H " << H << " t " << t;
      ASSERT_TRUE(Equal(mean.Stacked(), OracleMean(window))) << "H " << H << " t " << t;
      ASSERT_TRUE(Equal(accumulation.Stacked(), OracleMean(all))) << "H " << H << " t " << t;
    }
  }
}

TEST(ImageStackTest, ClearEmptiesTheStack) {
  std::mt19937 rng(3);
  ImageStack stack(StackArrangement::kCircularMedian, 8, 8, 5);
  for (int t = 0; t < 7; ++t) stack.AddUprightLayer(RandomLayer(&rng, 8, 8), cv::Mat());
  stack.Stacked();
  stack.Clear();
  EXPECT_EQ(stack.height(), 0);
  const cv::Mat only = RandomLayer(&rng, 8, 8);
  stack.AddUprightLayer(only, cv::Mat());
  EXPECT_TRUE(Equal(stack.Stacked(), only));
}

TEST(ImageStackTest, HandedOutStackedImageIsNotOverwritten) {
  std::mt19937 rng(4);
  ImageStack stack(StackArrangement::kCircularMedian, 6, 9, 3);
  stack.AddUprightLayer(RandomLayer(&rng, 6, 9), cv::Mat());
  const cv::Mat first = stack.Stacked();
  const cv::Mat copy = first.clone();
  for (int t = 0; t < 4; ++t) {
    stack.AddUprightLayer(RandomLayer(&rng, 6, 9), cv::Mat());
    stack.Stacked();
  }
  EXPECT_TRUE(Equal(first, copy));
}

// The upright convention: a mark ahead of the master (along the motion) is
// above the stack centre; a mark on the vehicle's right is right of it.
TEST(ImageStackTest, LayerIsUprightWithMotionPointingUp) {
  const int w = 40, l = 120;
  for (double deg : {0.0, 90.0, -150.0, 33.0}) {
    const double a = deg * M_PI / 180.0;
    const cv::Point2d d(std::cos(a), std::sin(a)), right(-d.y, d.x);
    const cv::Point2d centre(200.3, 180.6);
    cv::Mat frame(400, 400, CV_8UC1, cv::Scalar(0));
    const cv::Point2d ahead = centre + 40 * d, side = centre + 12 * right;
    // Bright 5x5 blocks around the two marks (pixel (c, r) covers [c, c+1)).
    for (const cv::Point2d p : {ahead, side}) {
      frame(cv::Rect(static_cast<int>(std::floor(p.x)) - 2, static_cast<int>(std::floor(p.y)) - 2,
                     5, 5))
          .setTo(255);
    }
    ImageStack stack(StackArrangement::kCircularMedian, w, l, 5);
    stack.AddLayer(frame, ImageFromUprightPatch(centre, a, w, l));
    const cv::Mat s = stack.Stacked();
    // Expected stack pixels: centre (w/2, l/2); ahead 40 px up; side 12 px right.
    EXPECT_EQ(s.at<uint8_t>(l / 2 - 40, w / 2), 255) << deg;
    EXPECT_EQ(s.at<uint8_t>(l / 2, w / 2 + 12), 255) << deg;
    EXPECT_EQ(s.at<uint8_t>(l / 2 + 40, w / 2), 0) << deg;
    EXPECT_EQ(s.at<uint8_t>(l / 2, w / 2 - 12), 0) << deg;
  }
}

TEST(ImageStackTest, PixelsOutsideTheFrameAre127) {
  const int w = 30, l = 90;
  cv::Mat frame(100, 120, CV_8UC1, cv::Scalar(10));
  const double a = 0.4;
  const Affine2 A = ImageFromUprightPatch({5.0, 20.0}, a, w, l);  // far across the corner
  ImageStack stack(StackArrangement::kCircularMean, w, l, 3);
  stack.AddLayer(frame, A);
  const cv::Mat s = stack.Stacked();
  int outside = 0, inside = 0;
  for (int v = 0; v < l; ++v) {
    for (int u = 0; u < w; ++u) {
      const cv::Point2d p = Apply(A, {u + 0.5, v + 0.5});
      const bool in = p.x >= 0 && p.x < frame.cols && p.y >= 0 && p.y < frame.rows;
      const bool deep = p.x >= 1 && p.x < frame.cols - 1 && p.y >= 1 && p.y < frame.rows - 1;
      if (!in) {
        ++outside;
        ASSERT_EQ(s.at<uint8_t>(v, u), kOutsideFill) << u << "," << v;
      } else if (deep) {
        ++inside;
        ASSERT_EQ(s.at<uint8_t>(v, u), 10) << u << "," << v;
      }
    }
  }
  EXPECT_GT(outside, 100);
  EXPECT_GT(inside, 100);
  // Far away (a diverged master): all fill, nothing valid, no overflow.
  ImageStack far(StackArrangement::kCircularMedian, w, l, 3);
  far.AddLayer(frame, ImageFromUprightPatch({1e12, -3e11}, 0.7, w, l));
  EXPECT_EQ(cv::countNonZero(far.Stacked() != kOutsideFill), 0);
  EXPECT_EQ(cv::countNonZero(far.StackedValid()), 0);
}

TEST(ImageStackTest, ValidIsTheMajorityOfInFrameLayers) {
  const int w = 4, l = 2;
  ImageStack stack(StackArrangement::kCircularMedian, w, l, 3);
  const cv::Mat layer(l, w, CV_8UC1, cv::Scalar(50));
  cv::Mat left(l, w, CV_8UC1, cv::Scalar(0));
  left.colRange(0, 2).setTo(255);  // only the left half inside
  stack.AddUprightLayer(layer, left);
  cv::Mat v = stack.StackedValid();
  EXPECT_EQ(v.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(v.at<uint8_t>(0, 3), 0);
  stack.AddUprightLayer(layer, cv::Mat());  // 2 layers: right half 1 of 2 inside
  v = stack.StackedValid();
  EXPECT_EQ(v.at<uint8_t>(1, 3), 0);
  stack.AddUprightLayer(layer, cv::Mat());  // 3 layers: 2 of 3 inside
  v = stack.StackedValid();
  EXPECT_EQ(v.at<uint8_t>(1, 3), 255);
  stack.AddUprightLayer(layer, left);  // the first (left) layer leaves: 2 of 3
  v = stack.StackedValid();
  EXPECT_EQ(v.at<uint8_t>(1, 3), 255);
  stack.AddUprightLayer(layer, left);  // 1 of 3 inside on the right
  v = stack.StackedValid();
  EXPECT_EQ(v.at<uint8_t>(1, 3), 0);
  EXPECT_EQ(v.at<uint8_t>(1, 0), 255);
}

// Oracle: cv::warpAffine (INTER_LINEAR, BORDER_CONSTANT 127) on a smooth
// image, for areas inside, across the border and far outside the frame.
TEST(ImageStackTest, SamplingMatchesOpenCvWarpAffine) {
  cv::Mat noise(150, 200, CV_32F);
  cv::theRNG().state = 77;
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3.0);
  cv::Mat frame;
  cv::normalize(noise, noise, 10, 245, cv::NORM_MINMAX);
  noise.convertTo(frame, CV_8U);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> cx(-60, 260), cy(-60, 210), angle(-M_PI, M_PI);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const cv::Point2d centre =
        trial < 4 ? cv::Point2d(100.25, 75.5) : cv::Point2d(cx(rng), cy(rng));
    const double a = trial == 0 ? 0.0 : (trial == 1 ? M_PI / 2 : angle(rng));
    const Affine2 A = ImageFromUprightPatch(centre, a, 30, 90);
    cv::Mat mine(90, 30, CV_8UC1), reference, baseline(90, 30, CV_8UC1);
    std::vector<int> rows, baseline_rows;
    const bool all_inside = SampleUpright(frame, A, &mine, &rows);
    // The 16-byte path (plain loops) gives the same bytes as the AVX2 one.
    SampleUpright(frame, A, &baseline, &baseline_rows, SimdWidth::kBaseline);
    ASSERT_TRUE(Equal(mine, baseline)) << "trial " << trial;
    ASSERT_EQ(rows, baseline_rows);
    cv::warpAffine(frame, reference, cv::Mat(OpenCvMapFromBoxConvention(A)), mine.size(),
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                   cv::Scalar(kOutsideFill));
    for (int v = 0; v < 90; ++v) {
      for (int u = 0; u < 30; ++u) {
        const cv::Point2d p = Apply(A, {u + 0.5, v + 0.5});
        const bool in = p.x >= 0 && p.x < frame.cols && p.y >= 0 && p.y < frame.rows;
        ASSERT_EQ(in, u >= rows[2 * v] && u < rows[2 * v + 1]) << "trial " << trial;
        if (!in) {
          ASSERT_EQ(mine.at<uint8_t>(v, u), kOutsideFill);
          ASSERT_FALSE(all_inside);
        } else {
          ASSERT_LE(std::abs(mine.at<uint8_t>(v, u) - reference.at<uint8_t>(v, u)), 2)
              << "trial " << trial << " u " << u << " v " << v;
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 30000);
}

// The vector sampler reads 4 bytes per neighbour row. On a frame that is a
// view into a larger image (rows not contiguous), on narrow frames and on a
// frame whose last byte ends a page followed by an inaccessible page (an
// over-read past the frame crashes the test), it gives the plain loops'
// bytes.
TEST(ImageStackTest, VectorSamplerEqualsPlainOnViewsAndNarrowFrames) {
  std::mt19937 rng(21);
  const cv::Mat big = RandomLayer(&rng, 300, 200);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), offset(-15, 15);
  for (const cv::Size size : {cv::Size(120, 90), cv::Size(37, 200), cv::Size(300, 11)}) {
    const cv::Mat view =
        big(cv::Rect(300 - size.width, 200 - size.height, size.width, size.height));
    cv::Mat guarded = view.clone();
#if defined(__unix__)
    const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
    const size_t bytes = view.total(), pages = (bytes + page - 1) / page;
    void* mem = mmap(nullptr, (pages + 1) * page, PROT_READ | PROT_WRITE,
                     MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    ASSERT_NE(mem, MAP_FAILED);
    ASSERT_EQ(mprotect(static_cast<uint8_t*>(mem) + pages * page, page, PROT_NONE), 0);
    uint8_t* data = static_cast<uint8_t*>(mem) + pages * page - bytes;
    guarded = cv::Mat(size, CV_8UC1, data);
    view.copyTo(guarded);
#endif
    for (int trial = 0; trial < 40; ++trial) {
      // Odd trials: around the bottom-right corner, the last bytes of the frame.
      const cv::Point2d centre =
          trial % 2 ? cv::Point2d(size.width - 20 + offset(rng), size.height - 20 + offset(rng))
                    : cv::Point2d(size.width / 2.0 + offset(rng), size.height / 2.0 + offset(rng));
      const Affine2 A = ImageFromUprightPatch(centre, angle(rng), 40, 120);
      cv::Mat fast(120, 40, CV_8UC1), plain(120, 40, CV_8UC1), fast_guarded(120, 40, CV_8UC1);
      std::vector<int> rows;
      SampleUpright(view, A, &fast, &rows);
      SampleUpright(guarded, A, &fast_guarded, &rows);
      SampleUpright(view, A, &plain, &rows, SimdWidth::kBaseline);
      ASSERT_TRUE(Equal(fast, plain)) << size << " trial " << trial;
      ASSERT_TRUE(Equal(fast_guarded, plain)) << size << " trial " << trial;
    }
#if defined(__unix__)
    guarded.release();
    munmap(mem, (pages + 1) * page);
#endif
  }
}

TEST(ImageStackTest, InFrameMaskMatchesPixelCentres) {
  cv::Mat mask;
  const Affine2 inside = ImageFromUprightPatch({50, 50}, 0.3, 10, 20);
  EXPECT_TRUE(InFrameMask(inside, {10, 20}, {100, 100}, &mask));
  const Affine2 across = ImageFromUprightPatch({2, 50}, 0.0, 10, 20);
  ASSERT_FALSE(InFrameMask(across, {10, 20}, {100, 100}, &mask));
  for (int v = 0; v < 20; ++v) {
    for (int u = 0; u < 10; ++u) {
      const cv::Point2d p = Apply(across, {u + 0.5, v + 0.5});
      EXPECT_EQ(mask.at<uint8_t>(v, u) != 0, p.x >= 0 && p.x < 100 && p.y >= 0 && p.y < 100);
    }
  }
}

}  // namespace
}  // namespace aerostack
