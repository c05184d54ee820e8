#include "aerostack/detection/lbp_gradient.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {

std::string_view ToString(GradientOperator op) {
  switch (op) {
    case GradientOperator::kLbp:
      return "lbp";
    case GradientOperator::kSobel:
      return "sobel";
    case GradientOperator::kClbp:
      return "clbp";
  }
  return "lbp";
}

bool FromString(std::string_view text, GradientOperator* op) {
  return EnumFromString(text, {GradientOperator::kLbp, GradientOperator::kSobel, GradientOperator::kClbp}, op);
}

void GradientOptions::DescribeFields(OptionSet* set) {
  set->AddEnum("gradient", &op,
               "gradient magnitude operator: clbp (default, measured best), lbp (reconstruction of "
               "the paper's LBP gradient) or sobel",
               {GradientOperator::kLbp, GradientOperator::kSobel, GradientOperator::kClbp});
  set->Add("lbp_points", &lbp_points, "LBP circle samples P (lbp, clbp)", Range{4, 32});
  set->Add("lbp_radius", &lbp_radius, "LBP circle radius R in px (lbp, clbp)", Range{1.0, 5.0});
  set->Add("lbp_tolerance", &lbp_tolerance,
           "LBP noise tolerance t in grey levels: bright iff g_p >= local mean + t",
           Range{0.0, 255.0});
}

void GradientOptions::Check() const { CheckFields(*this); }

int GradientOptions::SupportRadius() const {
  if (op == GradientOperator::kSobel) return 1;
  return static_cast<int>(std::ceil(lbp_radius - 1e-9));
}

namespace {

constexpr int kMaxPoints = 32;

// Bilinear circle samples as byte offsets into a padded image plus weights.
struct CircleSampler {
  int points = 0;
  int pad = 0;
  std::array<int, kMaxPoints> offset{};  // dy0 * step + dx0
  std::array<float, kMaxPoints> w00{}, w01{}, w10{}, w11{};
};

double SnapToInteger(double v) {
  const double r = std::round(v);
  return std::abs(v - r) < 1e-9 ? r : v;
}

CircleSampler MakeSampler(int points, double radius, size_t step) {
  CircleSampler s;
  s.points = points;
  s.pad = static_cast<int>(std::floor(radius)) + 1;
  for (int p = 0; p < points; ++p) {
    const double phi = 2.0 * std::numbers::pi * p / points;
    const double dx = SnapToInteger(radius * std::cos(phi));
    const double dy = SnapToInteger(-radius * std::sin(phi));
    const double x0 = std::floor(dx), y0 = std::floor(dy);
    const double fx = dx - x0, fy = dy - y0;
    s.offset[p] = static_cast<int>(y0) * static_cast<int>(step) + static_cast<int>(x0);
    s.w00[p] = static_cast<float>((1 - fx) * (1 - fy));
    s.w01[p] = static_cast<float>(fx * (1 - fy));
    s.w10[p] = static_cast<float>((1 - fx) * fy);
    s.w11[p] = static_cast<float>(fx * fy);
  }
  return s;
}

// Calls per_pixel(g_c, samples, out) for every pixel of `gray`.
template <typename PerPixel>
void ForEachCircle(const GradientOptions& options, const cv::Mat& gray, cv::Mat* magnitude,
                   PerPixel per_pixel) {
  thread_local cv::Mat padded;
  const int pad = static_cast<int>(std::floor(options.lbp_radius)) + 1;
  cv::copyMakeBorder(gray, padded, pad, pad, pad, pad, cv::BORDER_REPLICATE);
  const CircleSampler s = MakeSampler(options.lbp_points, options.lbp_radius, padded.step[0]);
  const size_t step = padded.step[0];
  std::array<float, kMaxPoints> g{};
  for (int y = 0; y < gray.rows; ++y) {
    const uint8_t* center_row = padded.ptr<uint8_t>(y + pad) + pad;
    float* out = magnitude->ptr<float>(y);
    for (int x = 0; x < gray.cols; ++x) {
      const uint8_t* c = center_row + x;
      for (int p = 0; p < s.points; ++p) {
        const uint8_t* q = c + s.offset[p];
        g[p] = s.w00[p] * q[0] + s.w01[p] * q[1] + s.w10[p] * q[step] + s.w11[p] * q[step + 1];
      }
      out[x] = per_pixel(static_cast<float>(*c), g, s.points);
    }
  }
}

void LbpMagnitude(const GradientOptions& options, const cv::Mat& gray, cv::Mat* magnitude) {
  const float tolerance = static_cast<float>(options.lbp_tolerance);
  ForEachCircle(options, gray, magnitude,
                [tolerance](float gc, const std::array<float, kMaxPoints>& g, int n) {
                  float sum = gc;
                  for (int p = 0; p < n; ++p) sum += g[p];
                  const float threshold = sum / static_cast<float>(n + 1) + tolerance;
                  uint32_t bright = 0;
                  float bright_sum = 0;
                  for (int p = 0; p < n; ++p) {
                    if (g[p] >= threshold) {
                      bright |= 1u << p;
                      bright_sum += g[p];
                    }
                  }
                  const uint32_t all = n == 32 ? 0xffffffffu : (1u << n) - 1u;
                  const uint32_t rotated = ((bright >> 1) | (bright << (n - 1))) & all;
                  if (std::popcount((bright ^ rotated) & all) != 2) return 0.0f;
                  const int n_bright = std::popcount(bright);
                  const float dark_sum = sum - gc - bright_sum;
                  return bright_sum / static_cast<float>(n_bright) -
                         dark_sum / static_cast<float>(n - n_bright);
                });
}

void ClbpMagnitude(const GradientOptions& options, const cv::Mat& gray, cv::Mat* magnitude) {
  ForEachCircle(options, gray, magnitude,
                [](float gc, const std::array<float, kMaxPoints>& g, int n) {
                  float sum = 0;
                  for (int p = 0; p < n; ++p) sum += std::abs(g[p] - gc);
                  return sum / static_cast<float>(n);
                });
}

void SobelMagnitude(const cv::Mat& gray, cv::Mat* magnitude) {
  thread_local cv::Mat gx, gy;
  cv::Sobel(gray, gx, CV_32F, 1, 0, 3, 0.25, 0, cv::BORDER_REPLICATE);
  cv::Sobel(gray, gy, CV_32F, 0, 1, 3, 0.25, 0, cv::BORDER_REPLICATE);
  cv::magnitude(gx, gy, *magnitude);
}

}  // namespace

void ComputeGradientMagnitude(const GradientOptions& options, const cv::Mat& gray,
                              cv::Mat* magnitude) {
  AEROSTACK_CHECK(gray.type() == CV_8UC1 && !gray.empty());
  AEROSTACK_CHECK(options.lbp_points >= 4 && options.lbp_points <= kMaxPoints);
  AEROSTACK_CHECK(options.lbp_radius >= 1.0 && std::isfinite(options.lbp_radius));
  magnitude->create(gray.size(), CV_32FC1);
  switch (options.op) {
    case GradientOperator::kLbp:
      LbpMagnitude(options, gray, magnitude);
      break;
    case GradientOperator::kClbp:
      ClbpMagnitude(options, gray, magnitude);
      break;
    case GradientOperator::kSobel:
      SobelMagnitude(gray, magnitude);
      break;
  }
}

}  // namespace aerostack
