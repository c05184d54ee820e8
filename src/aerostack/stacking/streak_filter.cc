#include "aerostack/stacking/streak_filter.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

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
  const int rows = image.rows, width = region.width, x0 = region.x;
  out->create(region.height, width, CV_8UC1);
  // One running histogram per column of the region, updated row by row so
  // that the image is read in memory order.
  thread_local std::vector<int> hist_store;
  thread_local std::vector<int> state;  // per column: n, median, below
  hist_store.assign(static_cast<size_t>(width) * 256, 0);
  state.assign(static_cast<size_t>(width) * 3, 0);
  auto update = [&](int y, int delta) {
    if (y < 0 || y >= rows) return;
    const uint8_t* px = image.ptr<uint8_t>(y) + x0;
    const uint8_t* ok = valid.empty() ? nullptr : valid.ptr<uint8_t>(y) + x0;
    for (int j = 0; j < width; ++j) {
      if (ok && !ok[j]) continue;
      const uint8_t v = px[j];
      int* st = &state[3 * j];
      hist_store[256 * j + v] += delta;
      st[0] += delta;
      if (v < st[1]) st[2] += delta;
    }
  };
  // The window of the first row, less its bottom row (added in the loop).
  for (int y = region.y - radius; y < region.y + radius; ++y) update(y, 1);
  for (int y = region.y; y < region.y + region.height; ++y) {
    update(y + radius, 1);
    if (y > region.y) update(y - radius - 1, -1);
    const uint8_t* px = image.ptr<uint8_t>(y) + x0;
    const uint8_t* ok = valid.empty() ? nullptr : valid.ptr<uint8_t>(y) + x0;
    uint8_t* o = out->ptr<uint8_t>(y - region.y);
    for (int j = 0; j < width; ++j) {
      int* st = &state[3 * j];
      const int* hist = &hist_store[256 * j];
      const int n = st[0];
      int median = st[1], below = st[2];
      const int rank = (n - 1) / 2;  // lower median
      while (median > 0 && below > rank) below -= hist[--median];
      while (median < 255 && below + hist[median] <= rank) below += hist[median++];
      st[1] = median;
      st[2] = below;
      o[j] = n > 0 && (!ok || ok[j]) ? cv::saturate_cast<uint8_t>(127 + int(px[j]) - median)
                                     : uint8_t(127);
    }
  }
}

}  // namespace aerostack
