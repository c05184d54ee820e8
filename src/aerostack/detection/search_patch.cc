#include "aerostack/detection/search_patch.h"

#include <algorithm>
#include <array>

namespace aerostack {

Box MapToImage(const SearchPatch& patch, const Box& patch_box) {
  const std::array<cv::Point2d, 4> corners = {cv::Point2d(patch_box.x, patch_box.y),
                                              cv::Point2d(patch_box.right(), patch_box.y),
                                              cv::Point2d(patch_box.right(), patch_box.bottom()),
                                              cv::Point2d(patch_box.x, patch_box.bottom())};
  std::vector<cv::Point2d> mapped;
  mapped.reserve(corners.size());
  for (const cv::Point2d& c : corners) mapped.push_back(Apply(patch.image_from_patch, c));
  return BoundingBox(mapped);
}

}  // namespace aerostack
