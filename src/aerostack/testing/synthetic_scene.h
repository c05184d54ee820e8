// Test and benchmark helper (no algorithm): a textured ground plane seen by a
// camera with a known, smoothly changing homography, with textured "vehicles"
// pasted at known subpixel positions. Independent of the simulator stage so
// that registration can be tested on its own; the exact H_curr_from_prev of
// every frame is known.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "aerostack/geometry/homography.h"

namespace aerostack::testing {

struct SceneVehicle {
  cv::Point2d start_ground;  // centre at frame 0, ground-plane px
  cv::Point2d velocity;      // ground-plane px/frame
  cv::Size size{20, 10};     // width x height of the texture, px
};

struct SceneFrame {
  cv::Mat image;
  Homography H_frame_from_ground;
  Homography H_curr_from_prev;                  // identity for frame 0
  std::vector<cv::Point2d> vehicle_centres;     // in this frame, px
  std::vector<cv::Point2d> vehicle_velocities;  // residual, frame px/frame
};

class SyntheticScene {
 public:
  // `ground` is the background texture (CV_8UC1); frames of `frame_size` look
  // at it through a camera drifting by `shift` px/frame, rotating by
  // `rotation` rad/frame and zooming by `zoom` per frame about the frame
  // centre.
  SyntheticScene(cv::Mat ground, cv::Size frame_size, cv::Point2d shift, double rotation,
                 double zoom, std::vector<SceneVehicle> vehicles, int seed = 1)
      : ground_(std::move(ground)),
        size_(frame_size),
        shift_(shift),
        rotation_(rotation),
        zoom_(zoom),
        vehicles_(std::move(vehicles)) {
    cv::RNG rng(seed);
    for (const auto& v : vehicles_) {
      cv::Mat tex(v.size, CV_8UC1);
      rng.fill(tex, cv::RNG::UNIFORM, 120, 250);
      cv::GaussianBlur(tex, tex, cv::Size(0, 0), 0.8);
      cv::rectangle(tex, cv::Rect(v.size.width / 4, 1, 2, v.size.height - 2), cv::Scalar(30),
                    cv::FILLED);
      cv::rectangle(tex, cv::Rect(0, 0, v.size.width, v.size.height), cv::Scalar(20), 1);
      textures_.push_back(tex);
    }
  }

  static cv::Mat Texture(cv::Size size, int seed, double sigma = 1.5) {
    cv::Mat noise(size, CV_8UC1);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::Mat smooth;
    cv::GaussianBlur(noise, smooth, cv::Size(0, 0), sigma);
    cv::normalize(smooth, smooth, 10, 245, cv::NORM_MINMAX);
    return smooth;
  }

  Homography FrameFromGround(int t) const {
    const double a = rotation_ * t, s = std::pow(zoom_, t);
    const cv::Point2d c(0.5 * size_.width, 0.5 * size_.height);
    // Frame centre looks at ground point g(t) = ground centre + t * shift.
    const cv::Point2d g(0.5 * ground_.cols + shift_.x * t, 0.5 * ground_.rows + shift_.y * t);
    const double ca = s * std::cos(a), sa = s * std::sin(a);
    return Homography(ca, -sa, c.x - (ca * g.x - sa * g.y),  //
                      sa, ca, c.y - (sa * g.x + ca * g.y),   //
                      0, 0, 1);
  }

  SceneFrame Render(int t) const {
    SceneFrame f;
    cv::Mat ground = ground_.clone();
    for (size_t i = 0; i < vehicles_.size(); ++i) {
      const auto& v = vehicles_[i];
      const cv::Point2d c = v.start_ground + v.velocity * t;
      // Paste into a region around the car only (alpha blend with the
      // antialiased coverage mask).
      const int x0 = static_cast<int>(std::floor(c.x - 0.5 * v.size.width)) - 2;
      const int y0 = static_cast<int>(std::floor(c.y - 0.5 * v.size.height)) - 2;
      const cv::Rect roi = cv::Rect(x0, y0, v.size.width + 5, v.size.height + 5) &
                           cv::Rect(0, 0, ground.cols, ground.rows);
      if (roi.empty()) continue;
      const cv::Matx23d paste(1, 0, c.x - 0.5 * v.size.width + 0.5 - roi.x, 0, 1,
                              c.y - 0.5 * v.size.height + 0.5 - roi.y);
      cv::Mat layer, mask;
      cv::warpAffine(textures_[i], layer, paste, roi.size(), cv::INTER_LINEAR);
      cv::warpAffine(cv::Mat(v.size, CV_8UC1, cv::Scalar(255)), mask, paste, roi.size(),
                     cv::INTER_LINEAR);
      cv::Mat patch = ground(roi);
      for (int r = 0; r < roi.height; ++r) {
        for (int col = 0; col < roi.width; ++col) {
          const float a = mask.at<uchar>(r, col) / 255.f;
          patch.at<uchar>(r, col) = cv::saturate_cast<uchar>((1.f - a) * patch.at<uchar>(r, col) +
                                                             a * layer.at<uchar>(r, col));
        }
      }
    }
    f.H_frame_from_ground = FrameFromGround(t);
    cv::warpPerspective(ground, f.image, cv::Mat(f.H_frame_from_ground), size_, cv::INTER_LINEAR,
                        cv::BORDER_REFLECT101);
    f.H_curr_from_prev = t == 0 ? Homography::eye()
                                : Homography(f.H_frame_from_ground * FrameFromGround(t - 1).inv());
    for (const auto& v : vehicles_) {
      const cv::Point2d c = v.start_ground + v.velocity * t;
      const cv::Point2d p = Apply(f.H_frame_from_ground, c);
      f.vehicle_centres.push_back(p);
      f.vehicle_velocities.push_back(Apply(f.H_frame_from_ground, c + v.velocity) - p);
    }
    return f;
  }

 private:
  cv::Mat ground_;
  cv::Size size_;
  cv::Point2d shift_;
  double rotation_, zoom_;
  std::vector<SceneVehicle> vehicles_;
  std::vector<cv::Mat> textures_;
};

}  // namespace aerostack::testing
