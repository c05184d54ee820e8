// Streak removal for stacked images (a [GUESS] beyond the paper, Sec. 4.4).
//
// A stack is upright: the master's motion points up the columns. Background
// that moves relative to the master therefore moves along the columns from
// layer to layer, so what of it survives the median or mean is streaked
// along them: lane lines and kerbs parallel to the motion stay sharp, dashes
// and texture smear into stripes. The master's vehicle is short along the
// columns. Subtracting from each pixel the median of its column over
// +- radius px (longer than a vehicle, so the vehicle is the minority in
// every window) leaves the vehicle and flattens the streaks, so the
// segmentation's quantile threshold takes the vehicle rather than a line.
#pragma once

#include <opencv2/core/mat.hpp>

namespace aerostack {

// out(y, x) = saturate(127 + image(y, x) - m(y, x)), where m(y, x) is the
// lower median (rank (n - 1) / 2) of the n valid pixels image(y', x) with
// |y' - y| <= radius. Pixels that are invalid, or whose window holds no valid
// pixel, become 127. `image` is CV_8UC1; `valid` is empty (all valid) or a
// CV_8UC1 mask of its size, nonzero = valid; radius >= 0. A running
// histogram per column (Huang et al. 1979): O(1) amortised per pixel.
void RemoveStreaks(const cv::Mat& image, const cv::Mat& valid, int radius, cv::Mat* out);
// The same for the pixels of `region` only (inside the image), whose windows
// still reach into the whole column; *out has the region's size.
void RemoveStreaks(const cv::Mat& image, const cv::Mat& valid, int radius, const cv::Rect& region,
                   cv::Mat* out);

}  // namespace aerostack
