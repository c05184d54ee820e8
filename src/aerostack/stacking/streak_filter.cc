#include "aerostack/stacking/streak_filter.h"

#include <algorithm>
#include <opencv2/core.hpp>

#include "aerostack/util/error.h"

namespace aerostack {

void RemoveStreaks(const cv::Mat& image, const cv::Mat& valid, int radius, cv::Mat* out) {
  RemoveStreaks(image, valid, radius, cv::Rect(0, 0, image.cols, image.rows), out);
}

void RemoveStreaks(const cv::Mat& image, const cv::Mat& valid, int radius, const cv::Rect& region,
                   cv::Mat* out) {
  AEROSTACK_CHECK(image.type() == CV_8UC1 && radius >= 0 && out != nullptr);
  AEROSTACK_CHECK(valid.empty() || (valid.type() == CV_8UC1 && valid.size() == image.size()));
  AEROSTACK_CHECK((region & cv::Rect(0, 0, image.cols, image.rows)) == region);
  AEROSTACK_CHECK(out->data == nullptr || out->data != image.data);
  const int rows = image.rows;
  out->create(region.height, region.width, CV_8UC1);
  int hist[256];
  for (int x = region.x; x < region.x + region.width; ++x) {
    auto is_valid = [&](int y) { return valid.empty() || valid.at<uint8_t>(y, x) != 0; };
    std::fill(hist, hist + 256, 0);
    int n = 0;                  // valid pixels in the window
    int median = 0, below = 0;  // below = window values < median
    auto update = [&](int y, int delta) {
      if (y < 0 || y >= rows || !is_valid(y)) return;
      const uint8_t v = image.at<uint8_t>(y, x);
      hist[v] += delta;
      n += delta;
      if (v < median) below += delta;
    };
    // The window of the first row, less its bottom row (added in the loop).
    for (int y = region.y - radius; y < region.y + radius; ++y) update(y, 1);
    for (int y = region.y; y < region.y + region.height; ++y) {
      update(y + radius, 1);
      if (y > region.y) update(y - radius - 1, -1);
      const int rank = (n - 1) / 2;
      while (median > 0 && below > rank) below -= hist[--median];
      while (median < 255 && below + hist[median] <= rank) below += hist[median++];
      out->at<uint8_t>(y - region.y, x - region.x) =
          n > 0 && is_valid(y)
              ? cv::saturate_cast<uint8_t>(127 + int(image.at<uint8_t>(y, x)) - median)
              : uint8_t(127);
    }
  }
}

}  // namespace aerostack
