// The unit of work of detection and segmentation: an upright image patch (a
// motion ROI rotated so that the motion direction points up, or a stacked
// image, which is upright by construction) and its map back to the image.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aerostack/geometry/box.h"
#include "aerostack/geometry/homography.h"

namespace aerostack {

struct SearchPatch {
  cv::Mat image;            // CV_8UC1, upright; 127 where outside the frame
  cv::Mat valid;            // CV_8UC1, 255 where pixels come from the frame; empty = all valid
  Affine2 image_from_patch = Affine2(1, 0, 0, 0, 1, 0);
  std::string source = "roi";  // "roi" or "stack"
  int stack_id = -1;        // master vector id when source == "stack"
  // Image position of that master vector (source == "stack"), NaN otherwise.
  cv::Point2d master_position{std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::quiet_NaN()};
  int cluster = -1;         // motion cluster the patch serves
};

struct ScoredBox {
  Box box;                  // patch coordinates
  double score = 1.0;
};

// Axis-aligned hull in image coordinates of a patch-coordinate box.
Box MapToImage(const SearchPatch& patch, const Box& patch_box);

// Keeps only the box whose image hull is nearest patch.master_position (0
// when the point is inside it), if at most radius_px away, else none. A patch
// without a master position keeps all boxes.
void KeepBoxNearestMaster(const SearchPatch& patch, double radius_px,
                          std::vector<ScoredBox>* boxes);

}  // namespace aerostack
