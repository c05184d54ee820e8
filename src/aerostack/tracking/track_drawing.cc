#include "aerostack/tracking/track_drawing.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

namespace aerostack {

void DrawTracks(const std::vector<TrackTrail>& trails, cv::Mat* bgr) {
  for (const TrackTrail& t : trails) {
    if (t.points.empty()) continue;
    // Golden-ratio hues: neighbouring ids get distinct colours.
    const int hue = static_cast<int>(std::fmod(t.id * 0.618033988749895, 1.0) * 180);
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 255, 255)), rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2BGR);
    const cv::Vec3b c = rgb.at<cv::Vec3b>(0, 0);
    const cv::Scalar colour(c[0], c[1], c[2]);
    std::vector<cv::Point> poly;
    for (const cv::Point2d& p : t.points) poly.emplace_back(cvRound(p.x), cvRound(p.y));
    if (poly.size() >= 2) cv::polylines(*bgr, poly, false, colour, 1, cv::LINE_AA);
    cv::putText(*bgr, std::to_string(t.id), poly.back() + cv::Point(4, -4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
  }
}

}  // namespace aerostack
