#include "aerostack/stacking/stack_view.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "aerostack/stacking/stack_manager.h"
#include "aerostack/stacking/stack_manager_impl.h"
#include "aerostack/util/error.h"

namespace aerostack {

using stacking_internal::Finite;

cv::Scalar MasterColor(int id) {
  static const cv::Scalar kPalette[] = {{255, 0, 0},   {255, 0, 255},  {0, 255, 255}, {0, 165, 255},
                                        {0, 255, 0},   {255, 255, 0},  {128, 0, 255}, {0, 0, 255},
                                        {255, 128, 0}, {128, 255, 128}};
  return kPalette[static_cast<size_t>(std::abs(id)) % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

bool RenderStackView(const cv::Mat& gray, const MotionFrame& motion, int master_id, int zoom,
                     StackManager* manager, cv::Mat* view_bgr) {
  AEROSTACK_CHECK(manager != nullptr && view_bgr != nullptr);
  const MasterInfo* info = manager->FindMaster(master_id);
  if (info == nullptr || info->stack_height == 0 || gray.empty()) return false;
  const cv::Mat stacked = manager->StackedImage(master_id);
  if (stacked.empty()) return false;
  zoom = std::clamp(zoom, 1, 8);
  const cv::Size size = stacked.size();
  cv::Mat original;
  cv::warpAffine(gray, original, cv::Mat(OpenCvMapFromBoxConvention(info->image_from_stack)), size,
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 cv::Scalar(kOutsideFill));
  const int gap = 4;
  view_bgr->create(size.height * zoom, 2 * size.width * zoom + gap, CV_8UC3);
  view_bgr->setTo(cv::Scalar(255, 255, 255));
  const cv::Mat* panels[2] = {&original, &stacked};
  const Affine2 stack_from_image = Invert(info->image_from_stack);
  const cv::Scalar colour = MasterColor(master_id);
  for (int p = 0; p < 2; ++p) {
    cv::Mat big, big_bgr;
    cv::resize(*panels[p], big, size * zoom, 0, 0, cv::INTER_NEAREST);
    cv::cvtColor(big, big_bgr, cv::COLOR_GRAY2BGR);
    const int x0 = p * (size.width * zoom + gap);
    big_bgr.copyTo((*view_bgr)(cv::Rect(x0, 0, big.cols, big.rows)));
    auto to_view = [&](cv::Point2d image_point) {
      const cv::Point2d s = Apply(stack_from_image, image_point);
      return cv::Point(static_cast<int>(std::lround(x0 + s.x * zoom)),
                       static_cast<int>(std::lround(s.y * zoom)));
    };
    for (const MotionVector& v : motion.vectors) {
      if (manager->MasterOfTrack(v.track_id) != master_id || !Finite(v)) continue;
      cv::circle(*view_bgr, to_view(v.position), std::max(1, zoom), colour, cv::FILLED);
    }
    const cv::Point c = to_view(info->position);
    const int arm = 4 * zoom;
    cv::line(*view_bgr, c - cv::Point(arm, 0), c + cv::Point(arm, 0), colour,
             std::max(1, zoom / 2));
    cv::line(*view_bgr, c - cv::Point(0, arm), c + cv::Point(0, arm), colour,
             std::max(1, zoom / 2));
  }
  return true;
}

}  // namespace aerostack
