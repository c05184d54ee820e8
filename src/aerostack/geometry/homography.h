// Homographies between frames. Naming says the direction:
//   x_curr = H_curr_from_prev * x_prev   (homogeneous pixel coordinates)
#pragma once

#include <vector>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

namespace aerostack {

using Homography = cv::Matx33d;

// Applies H to a pixel position (dehomogenised). Returns NaN coordinates if
// the point maps to infinity.
cv::Point2d Apply(const Homography& H, cv::Point2d p);
// H scaled so that H(2,2) == 1 (unchanged if H(2,2) is ~0).
Homography Normalized(const Homography& H);
// The four image corners of a w x h frame mapped by H.
std::vector<cv::Point2d> MappedCorners(const Homography& H, int w, int h);
// True if all nine entries are finite.
bool IsFinite(const Homography& H);

// Rigid upright frame of a stack or ROI patch: patch pixel (u, v) maps to
// image pixel x = image_from_patch * (u, v, 1).
using Affine2 = cv::Matx23d;
cv::Point2d Apply(const Affine2& A, cv::Point2d p);
Affine2 Invert(const Affine2& A);

// The affine map of an upright patch of size (width x length) whose centre
// sits at `center` in the image and whose "up" (-v) points along
// `direction_rad` (atan2(vy, vx) in the image). Patch centre is at
// (width/2, length/2).
Affine2 ImageFromUprightPatch(cv::Point2d center, double direction_rad, double width,
                              double length);

}  // namespace aerostack
