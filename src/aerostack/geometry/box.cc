#include "aerostack/geometry/box.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aerostack {

double IntersectionArea(const Box& a, const Box& b) {
  const double w = std::min(a.right(), b.right()) - std::max(a.x, b.x);
  const double h = std::min(a.bottom(), b.bottom()) - std::max(a.y, b.y);
  return w > 0 && h > 0 ? w * h : 0.0;
}

double IoU(const Box& a, const Box& b) {
  const double inter = IntersectionArea(a, b);
  if (inter <= 0) return 0.0;
  return inter / (a.area() + b.area() - inter);
}

double IntersectionOverSmaller(const Box& a, const Box& b) {
  const double smaller = std::min(a.area(), b.area());
  return smaller > 0 ? IntersectionArea(a, b) / smaller : 0.0;
}

Box BoundingBox(const std::vector<cv::Point2d>& points) {
  if (points.empty()) return {};
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -x0, y1 = -x0;
  for (const auto& p : points) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

Box Intersect(const Box& a, const Box& b) {
  const double x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const double x1 = std::min(a.right(), b.right()), y1 = std::min(a.bottom(), b.bottom());
  if (x1 <= x0 || y1 <= y0) return {x0, y0, 0, 0};
  return {x0, y0, x1 - x0, y1 - y0};
}

Box Pad(const Box& b, double m) { return {b.x - m, b.y - m, b.w + 2 * m, b.h + 2 * m}; }

cv::Point2d OrientedBox::axis() const { return {std::cos(angle_rad), std::sin(angle_rad)}; }
cv::Point2d OrientedBox::normal() const { return {-std::sin(angle_rad), std::cos(angle_rad)}; }

std::array<cv::Point2d, 4> OrientedBox::Corners() const {
  const cv::Point2d a = axis() * (0.5 * length), n = normal() * (0.5 * width);
  return {center + a + n, center + a - n, center - a - n, center - a + n};
}

Box OrientedBox::Hull() const {
  const auto c = Corners();
  return BoundingBox({c.begin(), c.end()});
}

bool OrientedBox::Contains(cv::Point2d p, double tolerance) const {
  const cv::Point2d d = p - center;
  return std::abs(d.dot(axis())) <= 0.5 * length + tolerance &&
         std::abs(d.dot(normal())) <= 0.5 * width + tolerance;
}

OrientedBox OrientedBoundingBox(const std::vector<cv::Point2d>& points, double angle_rad) {
  OrientedBox box;
  box.angle_rad = angle_rad;
  if (points.empty()) return box;
  const cv::Point2d a(std::cos(angle_rad), std::sin(angle_rad)), n(-a.y, a.x);
  double a0 = std::numeric_limits<double>::infinity(), a1 = -a0, n0 = a0, n1 = -a0;
  for (const auto& p : points) {
    const double pa = p.dot(a), pn = p.dot(n);
    a0 = std::min(a0, pa);
    a1 = std::max(a1, pa);
    n0 = std::min(n0, pn);
    n1 = std::max(n1, pn);
  }
  box.length = a1 - a0;
  box.width = n1 - n0;
  box.center = a * (0.5 * (a0 + a1)) + n * (0.5 * (n0 + n1));
  return box;
}

double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a <= 0) a += 2 * M_PI;
  return a - M_PI;
}

}  // namespace aerostack
