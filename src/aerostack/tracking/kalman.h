// Constant-velocity Kalman filter of one object's centre, in image pixels
// and seconds (Bar-Shalom et al., "Estimation with Applications to Tracking
// and Navigation", 2001, Sec. 6.3.2: discrete white-noise acceleration
// model).
//
// State x = (px, py, vx, vy): centre in px, velocity in px/s, both in the
// current frame's image coordinates. Between frames the state is first
// carried into the new image by the camera homography (WarpBy: position
// through H, velocity and covariance through H's Jacobian at the centre),
// then moved by the object's own velocity over the elapsed time (Predict,
// dt in seconds, so irregular frame spacing gives the right motion).
//   Predict:  x <- F x, P <- F P F^T + Q,  F = [I dt*I; 0 I],
//             Q = sigma_a^2 [dt^4/4 I, dt^3/2 I; dt^3/2 I, dt^2 I]
//   Update:   z = measured centre, S = P_pp + sigma_z^2 I,
//             K = P H^T S^-1, x <- x + K (z - px), P <- (I - K H) P
#pragma once

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "aerostack/geometry/homography.h"

namespace aerostack {

class ConstantVelocityFilter {
 public:
  // accel_sigma: process noise, px/s^2; measurement_sigma: centre noise, px;
  // initial_speed_sigma: velocity spread of a new object, px/s.
  ConstantVelocityFilter(cv::Point2d centre, double accel_sigma, double measurement_sigma,
                         double initial_speed_sigma);

  // Carries the state into the next image: x_curr = H_curr_from_prev x_prev.
  void WarpBy(const Homography& H_curr_from_prev);
  void Predict(double dt_s);
  // Squared Mahalanobis distance of a measured centre from the prediction.
  double Mahalanobis2(cv::Point2d z) const;
  void Update(cv::Point2d z);

  cv::Point2d position() const { return {x_(0), x_(1)}; }
  cv::Point2d velocity() const { return {x_(2), x_(3)}; }  // px/s
  const cv::Matx44d& covariance() const { return P_; }

 private:
  // S = P_pp + sigma_z^2 I, the covariance of the measured centre's residual.
  cv::Matx22d InnovationCovariance() const;

  cv::Matx41d x_;
  cv::Matx44d P_;
  double accel_var_;
  double measurement_var_;
};

// Jacobian d(H x)/dx of the dehomogenised map at `p` (2x2).
cv::Matx22d HomographyJacobian(const Homography& H, cv::Point2d p);

}  // namespace aerostack
