#include "aerostack/detection/roi_patch.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "aerostack/geometry/homography.h"
#include "aerostack/util/error.h"

namespace aerostack {

namespace {

// Patch side in px for an ROI extent.
int PatchSide(double extent) {
  AEROSTACK_CHECK_MSG(std::isfinite(extent) && extent >= 0, "ROI extent must be finite");
  const int side = std::max(1, static_cast<int>(std::ceil(extent - 1e-9)));
  AEROSTACK_CHECK_MSG(side <= kMaxRoiPatchSide, "ROI patch too large");
  return side;
}

// valid(v, u) = 255 iff the bilinear sample of patch pixel (u, v) reads only
// frame pixels: its source position in pixel-index coordinates
// (sx, sy) = M * (u, v, 1) lies in [0, cols-1] x [0, rows-1]. Along a patch
// row, sx and sy are linear in u, so the valid run is one interval.
// Pixels outside the valid run are set to 127 in `image` too, so partly
// blended border samples read as the plain fill.
void FillValid(const cv::Matx23d& M, cv::Size frame, cv::Mat* image, cv::Mat* valid) {
  constexpr double kEps = 1e-6;
  const double hi_x = frame.width - 1, hi_y = frame.height - 1;
  for (int v = 0; v < valid->rows; ++v) {
    double lo = 0, hi = valid->cols - 1;
    auto clip = [&](double a, double b, double limit) {
      // Keep u with 0 <= a*u + b <= limit.
      if (std::abs(a) < 1e-12) {
        if (b < -kEps || b > limit + kEps) hi = -1;
        return;
      }
      double u0 = (-kEps - b) / a, u1 = (limit + kEps - b) / a;
      if (u0 > u1) std::swap(u0, u1);
      lo = std::max(lo, u0);
      hi = std::min(hi, u1);
    };
    clip(M(0, 0), M(0, 1) * v + M(0, 2), hi_x);
    clip(M(1, 0), M(1, 1) * v + M(1, 2), hi_y);
    uint8_t* row = valid->ptr<uint8_t>(v);
    uint8_t* pixels = image->ptr<uint8_t>(v);
    const int cols = valid->cols;
    int first = cols, last = -1;
    if (hi >= lo) {
      first = static_cast<int>(std::ceil(lo));
      last = static_cast<int>(std::floor(hi));
    }
    if (last < first) {
      std::memset(row, 0, cols);
      std::memset(pixels, 127, cols);
      continue;
    }
    std::memset(row, 0, first);
    std::memset(pixels, 127, first);
    std::memset(row + first, 255, last - first + 1);
    std::memset(row + last + 1, 0, cols - last - 1);
    std::memset(pixels + last + 1, 127, cols - last - 1);
  }
}

}  // namespace

void ExtractRoiPatch(const cv::Mat& gray, const OrientedBox& roi, SearchPatch* patch) {
  AEROSTACK_CHECK(gray.type() == CV_8UC1 && !gray.empty());
  AEROSTACK_CHECK(std::isfinite(roi.center.x) && std::isfinite(roi.center.y) &&
                  std::isfinite(roi.angle_rad));
  const int width = PatchSide(roi.width);
  const int length = PatchSide(roi.length);
  patch->image_from_patch = ImageFromUprightPatch(roi.center, roi.angle_rad, width, length);
  patch->source = "roi";
  // OpenCV samples at integer pixel-index coordinates (centre of pixel c is
  // c); the project's continuous coordinates put it at c + 0.5.
  const Affine2& A = patch->image_from_patch;
  const cv::Matx23d M(A(0, 0), A(0, 1), A(0, 0) * 0.5 + A(0, 1) * 0.5 + A(0, 2) - 0.5,  //
                      A(1, 0), A(1, 1), A(1, 0) * 0.5 + A(1, 1) * 0.5 + A(1, 2) - 0.5);
  patch->image.create(length, width, CV_8UC1);
  cv::warpAffine(gray, patch->image, M, patch->image.size(),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, cv::Scalar(127));
  patch->valid.create(length, width, CV_8UC1);
  FillValid(M, gray.size(), &patch->image, &patch->valid);
}

void ExtractRoiPatch(const cv::Mat& gray, const MotionCluster& cluster, int cluster_index,
                     SearchPatch* patch) {
  ExtractRoiPatch(gray, cluster.roi, patch);
  patch->cluster = cluster_index;
}

}  // namespace aerostack
