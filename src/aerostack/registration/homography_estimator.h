// Robust frame-to-frame homography from tracked correspondences (paper Sec.
// 3.2, refs 46/47; METHOD.md item 2.3):
//   x_curr = H_curr_from_prev * x_prev.
// RANSAC (or OpenCV's USAC/MAGSAC) followed by Levenberg-Marquardt refinement
// on the inliers (cv::findHomography); with more than fit_max_correspondences
// tracks, that runs on an evenly spaced subset and Gauss-Newton then refines
// on all the tracks within ransac_threshold_px. Failure is a value: too few
// correspondences or inliers, a degenerate inlier configuration, or a
// transform that is implausible for one frame step (scale, shear and
// perspective outside the bounds in RegistrationOptions).
#pragma once

#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "aerostack/geometry/homography.h"
#include "aerostack/registration/registration_options.h"

namespace aerostack {

struct HomographyEstimate {
  bool success = false;
  Homography H_curr_from_prev = Homography::eye();  // identity unless success
  int correspondences = 0;
  int inliers = 0;                // reprojection error <= ransac_threshold_px
  double median_residual_px = 0;  // median reprojection error of the inliers
  std::string failure;            // why success is false
};

// Fits H to prev[i] -> curr[i]. *inlier_mask (optional) gets 1 per inlier of
// the final H. Deterministic for a given options.seed.
HomographyEstimate EstimateHomography(const RegistrationOptions& options,
                                      const std::vector<cv::Point2f>& prev,
                                      const std::vector<cv::Point2f>& curr, cv::Size image_size,
                                      std::vector<uchar>* inlier_mask);

// True if H is finite and within the per-frame scale / anisotropy /
// perspective bounds of `options` for an image of `image_size`; otherwise
// false with the reason in *why (optional).
bool IsPlausibleHomography(const RegistrationOptions& options, const Homography& H,
                           cv::Size image_size, std::string* why);

}  // namespace aerostack
