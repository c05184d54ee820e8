#include "aerostack/detection/channel_features.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {

void ChannelOptions::DescribeFields(OptionSet* set) {
  set->Add("shrink", &shrink, "cell size of the aggregated channels, px", Range{1, 8});
  set->Add("orientation_bins", &orientation_bins,
           "gradient orientation histogram bins over [0, pi)", Range{1, 16});
  set->Add("pre_smooth_radius", &pre_smooth_radius,
           "convTri radius applied to the intensity before the gradients, px", Range{0, 8});
  set->Add("norm_radius", &norm_radius,
           "convTri radius of the local average that normalises the gradient magnitude, px",
           Range{0, 32});
  set->Add("norm_constant", &norm_constant,
           "constant added to the local magnitude average (intensity in [0, 1])", Range{1e-6, 1.0});
  set->Add("post_smooth_radius", &post_smooth_radius,
           "convTri radius applied to the aggregated cells, cells", Range{0, 4});
}

void ChannelOptions::Check() const { CheckFields(*this); }

void ConvTri(const cv::Mat& in, int radius, cv::Mat* out) {
  AEROSTACK_CHECK(in.type() == CV_32FC1);
  if (radius <= 0 || in.empty()) {
    if (out->data != in.data) in.copyTo(*out);
    return;
  }
  cv::Mat kernel(1, 2 * radius + 1, CV_32F);
  const float norm = 1.0f / static_cast<float>((radius + 1) * (radius + 1));
  for (int i = 0; i <= 2 * radius; ++i) {
    kernel.at<float>(0, i) = static_cast<float>(radius + 1 - std::abs(i - radius)) * norm;
  }
  cv::sepFilter2D(in, *out, CV_32F, kernel, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
}

void ComputeChannels(const ChannelOptions& options, const cv::Mat& grey, ChannelScratch* scratch,
                     ChannelImage* out) {
  AEROSTACK_CHECK(grey.type() == CV_8UC1);
  const int shrink = options.shrink;
  const int bins = options.orientation_bins;
  out->channels = options.num_channels();
  out->cells_w = grey.cols / shrink;
  out->cells_h = grey.rows / shrink;
  out->data.assign(static_cast<size_t>(out->channels) * out->cells_w * out->cells_h, 0.0f);
  if (out->cells_w == 0 || out->cells_h == 0) return;

  grey.convertTo(scratch->intensity, CV_32F, 1.0 / 255.0);
  ConvTri(scratch->intensity, options.pre_smooth_radius, &scratch->smoothed);
  const cv::Mat& I = scratch->smoothed;
  const int w = I.cols, h = I.rows;

  // Gradient magnitude and orientation in [0, pi).
  scratch->magnitude.create(h, w, CV_32F);
  scratch->orientation.create(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    const float* row = I.ptr<float>(y);
    const float* up = I.ptr<float>(y > 0 ? y - 1 : y);
    const float* down = I.ptr<float>(y + 1 < h ? y + 1 : y);
    const float dy_scale = (y > 0 && y + 1 < h) ? 0.5f : 1.0f;
    float* mag = scratch->magnitude.ptr<float>(y);
    float* ori = scratch->orientation.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const int xl = x > 0 ? x - 1 : x, xr = x + 1 < w ? x + 1 : x;
      const float dx_scale = (x > 0 && x + 1 < w) ? 0.5f : 1.0f;
      const float gx = (row[xr] - row[xl]) * dx_scale;
      const float gy = (down[x] - up[x]) * dy_scale;
      mag[x] = std::sqrt(gx * gx + gy * gy);
      float o = std::atan2(gy, gx);
      if (o < 0.0f) o += static_cast<float>(M_PI);
      if (o >= static_cast<float>(M_PI)) o -= static_cast<float>(M_PI);
      ori[x] = o;
    }
  }
  ConvTri(scratch->magnitude, options.norm_radius, &scratch->magnitude_avg);
  const float norm_constant = static_cast<float>(options.norm_constant);
  const float bins_per_rad = static_cast<float>(bins / M_PI);

  // Sum-pooling into cells; normalised magnitude, orientation interpolation.
  const int cw = out->cells_w, plane = out->plane_size();
  float* data = out->data.data();
  for (int y = 0; y < out->cells_h * shrink; ++y) {
    const float* inten = I.ptr<float>(y);
    const float* mag = scratch->magnitude.ptr<float>(y);
    const float* avg = scratch->magnitude_avg.ptr<float>(y);
    const float* ori = scratch->orientation.ptr<float>(y);
    float* cell_row = data + (y / shrink) * cw;
    for (int x = 0; x < cw * shrink; ++x) {
      float* cell = cell_row + x / shrink;
      const float m = mag[x] / (avg[x] + norm_constant);
      cell[0] += inten[x];
      cell[plane] += m;
      const float o = ori[x] * bins_per_rad;
      int b0 = static_cast<int>(o);
      const float frac = o - static_cast<float>(b0);
      if (b0 >= bins) b0 -= bins;
      const int b1 = b0 + 1 < bins ? b0 + 1 : 0;
      cell[(2 + b0) * plane] += m * (1.0f - frac);
      cell[(2 + b1) * plane] += m * frac;
    }
  }

  if (options.post_smooth_radius > 0) {
    for (int c = 0; c < out->channels; ++c) {
      cv::Mat header(out->cells_h, out->cells_w, CV_32F, data + c * plane);
      ConvTri(header, options.post_smooth_radius, &scratch->row_tmp);
      scratch->row_tmp.copyTo(header);
    }
  }
}

int WindowFeatureCount(const ChannelOptions& options, int window_w, int window_h) {
  return options.num_channels() * (window_w / options.shrink) * (window_h / options.shrink);
}

std::vector<int32_t> WindowFeatureOffsets(const ChannelOptions& options, int window_w, int window_h,
                                          int image_cells_w, int image_cells_h) {
  AEROSTACK_CHECK(window_w % options.shrink == 0 && window_h % options.shrink == 0);
  const int ww = window_w / options.shrink, wh = window_h / options.shrink;
  std::vector<int32_t> offsets;
  offsets.reserve(static_cast<size_t>(options.num_channels()) * ww * wh);
  for (int c = 0; c < options.num_channels(); ++c) {
    for (int y = 0; y < wh; ++y) {
      for (int x = 0; x < ww; ++x) {
        offsets.push_back((c * image_cells_h + y) * image_cells_w + x);
      }
    }
  }
  return offsets;
}

}  // namespace aerostack
