#include "aerostack/tracking/kalman.h"

#include <cmath>

namespace aerostack {

namespace {

cv::Matx22d Inverse(const cv::Matx22d& S) {
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  return cv::Matx22d(S(1, 1), -S(0, 1), -S(1, 0), S(0, 0)) * (1.0 / det);
}

}  // namespace

cv::Matx22d HomographyJacobian(const Homography& H, cv::Point2d p) {
  const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
  const double u = (H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2)) / w;
  const double v = (H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2)) / w;
  return {(H(0, 0) - H(2, 0) * u) / w, (H(0, 1) - H(2, 1) * u) / w,
          (H(1, 0) - H(2, 0) * v) / w, (H(1, 1) - H(2, 1) * v) / w};
}

ConstantVelocityFilter::ConstantVelocityFilter(cv::Point2d centre, double accel_sigma,
                                               double measurement_sigma,
                                               double initial_speed_sigma)
    : x_(centre.x, centre.y, 0, 0),
      P_(cv::Matx44d::zeros()),
      accel_var_(accel_sigma * accel_sigma),
      measurement_var_(measurement_sigma * measurement_sigma) {
  P_(0, 0) = P_(1, 1) = measurement_var_;
  P_(2, 2) = P_(3, 3) = initial_speed_sigma * initial_speed_sigma;
}

void ConstantVelocityFilter::WarpBy(const Homography& H) {
  const cv::Point2d p = position();
  const cv::Point2d q = Apply(H, p);
  if (!std::isfinite(q.x) || !std::isfinite(q.y)) return;
  const cv::Matx22d J = HomographyJacobian(H, p);
  const cv::Vec2d v = J * cv::Vec2d(x_(2), x_(3));
  x_ = cv::Matx41d(q.x, q.y, v[0], v[1]);
  cv::Matx44d T = cv::Matx44d::zeros();
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      T(r, c) = J(r, c);
      T(r + 2, c + 2) = J(r, c);
    }
  }
  P_ = T * P_ * T.t();
}

void ConstantVelocityFilter::Predict(double dt) {
  if (!(dt > 0)) return;
  cv::Matx44d F = cv::Matx44d::eye();
  F(0, 2) = F(1, 3) = dt;
  const double q4 = accel_var_ * dt * dt * dt * dt / 4, q3 = accel_var_ * dt * dt * dt / 2,
               q2 = accel_var_ * dt * dt;
  cv::Matx44d Q = cv::Matx44d::zeros();
  Q(0, 0) = Q(1, 1) = q4;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q3;
  Q(2, 2) = Q(3, 3) = q2;
  x_ = F * x_;
  P_ = F * P_ * F.t() + Q;
}

cv::Matx22d ConstantVelocityFilter::InnovationCovariance() const {
  return {P_(0, 0) + measurement_var_, P_(0, 1), P_(1, 0), P_(1, 1) + measurement_var_};
}

double ConstantVelocityFilter::Mahalanobis2(cv::Point2d z) const {
  const cv::Matx22d S = InnovationCovariance();
  const cv::Vec2d y(z.x - x_(0), z.y - x_(1));
  const cv::Vec2d s = Inverse(S) * y;
  return y.dot(s);
}

void ConstantVelocityFilter::Update(cv::Point2d z) {
  const cv::Matx22d S_inv = Inverse(InnovationCovariance());
  cv::Matx<double, 4, 2> PHt;
  for (int r = 0; r < 4; ++r) {
    PHt(r, 0) = P_(r, 0);
    PHt(r, 1) = P_(r, 1);
  }
  const cv::Matx<double, 4, 2> K = PHt * S_inv;
  const cv::Vec2d y(z.x - x_(0), z.y - x_(1));
  for (int r = 0; r < 4; ++r) x_(r) += K(r, 0) * y[0] + K(r, 1) * y[1];
  cv::Matx44d KH = cv::Matx44d::zeros();
  for (int r = 0; r < 4; ++r) {
    KH(r, 0) = K(r, 0);
    KH(r, 1) = K(r, 1);
  }
  P_ = (cv::Matx44d::eye() - KH) * P_;
  P_ = 0.5 * (P_ + P_.t());
}

}  // namespace aerostack
