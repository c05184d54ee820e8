#include "aerostack/detection/channel_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

namespace aerostack {
namespace {

// Independent, slow oracle in double precision: full-resolution planes,
// explicit symmetric borders, direct convolution, then pooling.
std::vector<double> TriKernel(int r) {
  std::vector<double> k;
  for (int i = -r; i <= r; ++i) k.push_back((r + 1 - std::abs(i)) / double((r + 1) * (r + 1)));
  return k;
}
int Reflect(int i, int n) {
  while (i < 0 || i >= n) i = i < 0 ? -i - 1 : 2 * n - i - 1;
  return i;
}
std::vector<double> ConvTriOracle(const std::vector<double>& in, int w, int h, int r) {
  if (r == 0) return in;
  const auto k = TriKernel(r);
  std::vector<double> tmp(in.size()), out(in.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int i = -r; i <= r; ++i) s += k[i + r] * in[y * w + Reflect(x + i, w)];
      tmp[y * w + x] = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int i = -r; i <= r; ++i) s += k[i + r] * tmp[Reflect(y + i, h) * w + x];
      out[y * w + x] = s;
    }
  return out;
}

ChannelImage Oracle(const ChannelOptions& o, const cv::Mat& grey) {
  const int w = grey.cols, h = grey.rows, bins = o.orientation_bins;
  std::vector<double> I(w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) I[y * w + x] = grey.at<uint8_t>(y, x) / 255.0;
  I = ConvTriOracle(I, w, h, o.pre_smooth_radius);
  std::vector<double> M(w * h), O(w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double gx, gy;
      if (x == 0)
        gx = I[y * w + 1] - I[y * w];
      else if (x == w - 1)
        gx = I[y * w + x] - I[y * w + x - 1];
      else
        gx = 0.5 * (I[y * w + x + 1] - I[y * w + x - 1]);
      if (y == 0)
        gy = I[w + x] - I[x];
      else if (y == h - 1)
        gy = I[y * w + x] - I[(y - 1) * w + x];
      else
        gy = 0.5 * (I[(y + 1) * w + x] - I[(y - 1) * w + x]);
      M[y * w + x] = std::hypot(gx, gy);
      double a = std::atan2(gy, gx);
      if (a < 0) a += M_PI;
      if (a >= M_PI) a -= M_PI;
      O[y * w + x] = a;
    }
  const auto S = ConvTriOracle(M, w, h, o.norm_radius);
  const int cw = w / o.shrink, chh = h / o.shrink, nc = o.num_channels();
  std::vector<std::vector<double>> planes(nc, std::vector<double>(cw * chh, 0.0));
  for (int y = 0; y < chh * o.shrink; ++y)
    for (int x = 0; x < cw * o.shrink; ++x) {
      const int cell = (y / o.shrink) * cw + x / o.shrink;
      const double m = M[y * w + x] / (S[y * w + x] + o.norm_constant);
      planes[0][cell] += I[y * w + x];
      planes[1][cell] += m;
      const double b = O[y * w + x] * bins / M_PI;
      const int b0 = static_cast<int>(std::floor(b)) % bins;
      const double f = b - std::floor(b);
      planes[2 + b0][cell] += m * (1 - f);
      planes[2 + (b0 + 1) % bins][cell] += m * f;
    }
  ChannelImage out;
  out.cells_w = cw;
  out.cells_h = chh;
  out.channels = nc;
  for (auto& p : planes) {
    p = ConvTriOracle(p, cw, chh, o.post_smooth_radius);
    for (double v : p) out.data.push_back(static_cast<float>(v));
  }
  return out;
}

TEST(ChannelFeaturesTest, MatchesDirectOracleOnRandomImage) {
  std::mt19937 rng(7);
  cv::Mat grey(37, 29, CV_8UC1);  // not a multiple of shrink: last row/column dropped
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) grey.at<uint8_t>(y, x) = rng() % 256;
  for (int shrink : {1, 2, 4}) {
    ChannelOptions o;
    o.shrink = shrink;
    ChannelScratch scratch;
    ChannelImage fast;
    ComputeChannels(o, grey, &scratch, &fast);
    const ChannelImage slow = Oracle(o, grey);
    ASSERT_EQ(fast.cells_w, slow.cells_w);
    ASSERT_EQ(fast.cells_h, slow.cells_h);
    ASSERT_EQ(fast.data.size(), slow.data.size());
    constexpr double kTol = 2e-4;  // float vs double arithmetic, relative
    for (size_t i = 0; i < fast.data.size(); ++i) {
      ASSERT_NEAR(fast.data[i], slow.data[i], kTol * (1.0 + std::fabs(slow.data[i])))
          << "shrink " << shrink << " index " << i;
    }
  }
}

TEST(ChannelFeaturesTest, ConstantImageHasIntensityOnlyAndZeroGradients) {
  cv::Mat grey(20, 16, CV_8UC1, cv::Scalar(51));
  ChannelOptions o;
  ChannelScratch scratch;
  ChannelImage ch;
  ComputeChannels(o, grey, &scratch, &ch);
  ASSERT_EQ(ch.cells_w, 8);
  ASSERT_EQ(ch.cells_h, 10);
  for (int y = 0; y < ch.cells_h; ++y)
    for (int x = 0; x < ch.cells_w; ++x) {
      EXPECT_NEAR(ch.at(0, y, x), 4 * 51 / 255.0, 1e-5);
      for (int c = 1; c < ch.channels; ++c) EXPECT_EQ(ch.at(c, y, x), 0.0f);
    }
}

TEST(ChannelFeaturesTest, DiagonalRampSplitsBetweenTwoNearestBins) {
  // I = x + y: orientation pi/4 everywhere = 1.5 bins of 30 degrees, so bins
  // 1 and 2 get half the magnitude each and the other bins nothing.
  cv::Mat grey(32, 32, CV_8UC1);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) grey.at<uint8_t>(y, x) = static_cast<uint8_t>(2 * (x + y));
  ChannelOptions o;
  ChannelScratch scratch;
  ChannelImage ch;
  ComputeChannels(o, grey, &scratch, &ch);
  for (int y = 2; y < ch.cells_h - 2; ++y)
    for (int x = 2; x < ch.cells_w - 2; ++x) {
      const float m = ch.at(1, y, x);
      EXPECT_GT(m, 0.0f);
      EXPECT_NEAR(ch.at(2 + 1, y, x), 0.5f * m, 1e-4 * m);
      EXPECT_NEAR(ch.at(2 + 2, y, x), 0.5f * m, 1e-4 * m);
      for (int b : {0, 3, 4, 5}) EXPECT_NEAR(ch.at(2 + b, y, x), 0.0f, 1e-6);
    }
}

TEST(ChannelFeaturesTest, WindowOffsetsAddressTheWindowCells) {
  std::mt19937 rng(3);
  cv::Mat grey(40, 50, CV_8UC1);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) grey.at<uint8_t>(y, x) = rng() % 256;
  ChannelOptions o;
  ChannelScratch scratch;
  ChannelImage ch;
  ComputeChannels(o, grey, &scratch, &ch);
  const auto offsets = WindowFeatureOffsets(o, 16, 32, ch.cells_w, ch.cells_h);
  ASSERT_EQ(static_cast<int>(offsets.size()), WindowFeatureCount(o, 16, 32));
  ASSERT_EQ(offsets.size(), 1024u);
  const int cx = 5, cy = 2;
  const float* base = ch.data.data() + cy * ch.cells_w + cx;
  int f = 0;
  for (int c = 0; c < ch.channels; ++c)
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 8; ++x, ++f) ASSERT_EQ(base[offsets[f]], ch.at(c, cy + y, cx + x));
}

}  // namespace
}  // namespace aerostack
