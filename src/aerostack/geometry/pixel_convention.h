// The pixel convention of aerostack, stated once.
//
// Pixel (c, r) covers [c, c+1) x [r, r+1): its centre is (c + 1/2, r + 1/2).
// Boxes (box.h), patches (image_from_patch), stacks (image_from_stack) and
// homographies between frames all use these continuous coordinates.
// OpenCV's geometric functions (warpAffine, remap, the corner and KLT
// positions) and the simulator's polygons put pixel centres at integers; the
// converters below move between the two.
#pragma once

#include <opencv2/core/types.hpp>

#include "aerostack/geometry/homography.h"

namespace aerostack {

// An integer-centred point (OpenCV, simulator polygons) in aerostack's
// continuous coordinates, and back.
inline cv::Point2d ContinuousFromCentred(cv::Point2d p) { return p + cv::Point2d(0.5, 0.5); }
inline cv::Point2d CentredFromContinuous(cv::Point2d p) { return p - cv::Point2d(0.5, 0.5); }

// Sampling map for cv::warpAffine(..., WARP_INVERSE_MAP) from a map in the
// continuous convention: x_cv = A (u_cv + 1/2, v_cv + 1/2) - 1/2.
Affine2 OpenCvMapFromBoxConvention(const Affine2& image_from_stack);

}  // namespace aerostack
