#include "aerostack/detection/search_patch.h"

#include <algorithm>
#include <array>
#include <cmath>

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

void KeepBoxNearestMaster(const SearchPatch& patch, double radius_px,
                          std::vector<ScoredBox>* boxes) {
  const cv::Point2d m = patch.master_position;
  if (boxes->empty() || !(std::isfinite(m.x) && std::isfinite(m.y))) return;
  double best = INFINITY;
  size_t best_i = 0;
  for (size_t i = 0; i < boxes->size(); ++i) {
    const Box b = MapToImage(patch, (*boxes)[i].box);
    const double dx = std::max({b.x - m.x, 0.0, m.x - b.right()});
    const double dy = std::max({b.y - m.y, 0.0, m.y - b.bottom()});
    const double d = std::hypot(dx, dy);
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  if (!(best <= radius_px)) {
    boxes->clear();
    return;
  }
  const ScoredBox keep = (*boxes)[best_i];
  boxes->assign(1, keep);
}

}  // namespace aerostack
