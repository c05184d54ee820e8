#include "aerostack/motion/motion_output.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostack/io/homography_io.h"
#include "aerostack/util/error.h"

namespace aerostack {

namespace {
cv::Point ToPixel(cv::Point2d p) { return {cvRound(p.x), cvRound(p.y)}; }
}  // namespace

void DrawMotionOverlay(const cv::Mat& gray, const MotionFrame& motion, cv::Mat* bgr,
                       double arrow_frames) {
  AEROSTACK_CHECK(bgr != nullptr && !gray.empty() && gray.type() == CV_8UC1);
  cv::cvtColor(gray, *bgr, cv::COLOR_GRAY2BGR);
  const cv::Scalar red(0, 0, 255), yellow(0, 255, 255), cyan(255, 255, 0);
  for (const auto& p : motion.stationary) cv::circle(*bgr, ToPixel(p), 1, red, cv::FILLED);
  for (const auto& v : motion.vectors) {
    const cv::Point2d tail = v.position - v.velocity * arrow_frames;
    cv::arrowedLine(*bgr, ToPixel(tail), ToPixel(v.position), yellow, 1, cv::LINE_8, 0, 0.3);
  }
  for (const auto& c : motion.clusters) {
    cv::rectangle(*bgr, cv::Rect2d(c.box.x, c.box.y, c.box.w, c.box.h), cyan, 1);
  }
}

void WriteMotionOverlay(const std::string& path, const cv::Mat& gray, const MotionFrame& motion) {
  cv::Mat bgr;
  DrawMotionOverlay(gray, motion, &bgr);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error(path + ": cannot write the motion overlay image");
}

Homography EstimatedHomography(const MotionFrame& motion) {
  if (motion.registered) return motion.H_curr_from_prev;
  return motion.frame_index == 0 ? Homography::eye() : Homography::zeros();
}

std::string FormatEstimatedHomographyLine(const MotionFrame& motion) {
  return FormatHomographyLine(motion.frame_index, EstimatedHomography(motion));
}

}  // namespace aerostack
