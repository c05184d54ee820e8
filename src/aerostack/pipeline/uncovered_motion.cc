#include "aerostack/pipeline/uncovered_motion.h"

#include <algorithm>

namespace aerostack {

bool IsCovered(cv::Point2d position, const std::vector<Box>& stack_boxes, double margin_px) {
  return std::any_of(stack_boxes.begin(), stack_boxes.end(),
                     [&](const Box& b) { return Pad(b, margin_px).Contains(position); });
}

int CountUncovered(const std::vector<cv::Point2d>& members, const std::vector<Box>& stack_boxes,
                   double margin_px) {
  return static_cast<int>(std::count_if(members.begin(), members.end(), [&](cv::Point2d p) {
    return !IsCovered(p, stack_boxes, margin_px);
  }));
}

bool KeepUncoveredBox(const Box& roi_box, const std::vector<cv::Point2d>& members,
                      const std::vector<Box>& stack_boxes, double margin_px, int min_vectors) {
  for (const Box& b : stack_boxes) {
    if (roi_box.Contains(b.center())) return false;
  }
  int uncovered = 0, covered = 0;
  for (const cv::Point2d& p : members) {
    if (!roi_box.Contains(p)) continue;
    (IsCovered(p, stack_boxes, margin_px) ? covered : uncovered) += 1;
  }
  return uncovered >= min_vectors && uncovered > covered;
}

}  // namespace aerostack
