#include "aerostack/geometry/homography.h"

#include <cmath>
#include <limits>

namespace aerostack {

cv::Point2d Apply(const Homography& H, cv::Point2d p) {
  const double x = H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2);
  const double y = H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2);
  const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
  if (std::abs(w) < 1e-12) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  return {x / w, y / w};
}

Homography Normalized(const Homography& H) {
  if (std::abs(H(2, 2)) < 1e-12) return H;
  return H * (1.0 / H(2, 2));
}

bool IsFinite(const Homography& H) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(H.val[i])) return false;
  }
  return true;
}

std::vector<cv::Point2d> MappedCorners(const Homography& H, int w, int h) {
  return {Apply(H, {0.0, 0.0}), Apply(H, {double(w), 0.0}), Apply(H, {double(w), double(h)}),
          Apply(H, {0.0, double(h)})};
}

cv::Point2d Apply(const Affine2& A, cv::Point2d p) {
  return {A(0, 0) * p.x + A(0, 1) * p.y + A(0, 2), A(1, 0) * p.x + A(1, 1) * p.y + A(1, 2)};
}

Affine2 Invert(const Affine2& A) {
  const double det = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
  const double i00 = A(1, 1) / det, i01 = -A(0, 1) / det;
  const double i10 = -A(1, 0) / det, i11 = A(0, 0) / det;
  return {i00, i01, -(i00 * A(0, 2) + i01 * A(1, 2)), i10, i11, -(i10 * A(0, 2) + i11 * A(1, 2))};
}

Affine2 ImageFromUprightPatch(cv::Point2d center, double direction_rad, double width,
                              double length) {
  // Patch axes in the image: -v (up) is the motion direction d, +u is the
  // direction d rotated by +90 degrees in image coordinates (y down), i.e.
  // the right-hand side of a vehicle driving up.
  const cv::Point2d d(std::cos(direction_rad), std::sin(direction_rad));
  const cv::Point2d u(-d.y, d.x);
  const cv::Point2d v = -d;
  // x = center + u * (pu - width/2) + v * (pv - length/2)
  const cv::Point2d t = center - u * (0.5 * width) - v * (0.5 * length);
  return {u.x, v.x, t.x, u.y, v.y, t.y};
}

}  // namespace aerostack
