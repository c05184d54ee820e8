// Axis-aligned and oriented boxes in image pixels.
//
// Convention: pixel (c, r) covers [c, c+1) x [r, r+1); a Box is continuous
// (x, y, w, h) with area w*h, as in NIST F4DE's OBox (no "+1").
#pragma once

#include <array>
#include <vector>

#include <opencv2/core/types.hpp>

namespace aerostack {

struct Box {
  double x = 0, y = 0, w = 0, h = 0;

  double area() const { return w > 0 && h > 0 ? w * h : 0.0; }
  double right() const { return x + w; }
  double bottom() const { return y + h; }
  cv::Point2d center() const { return {x + 0.5 * w, y + 0.5 * h}; }
  bool Contains(cv::Point2d p) const { return p.x >= x && p.x < x + w && p.y >= y && p.y < y + h; }
  bool operator==(const Box&) const = default;
};

double IntersectionArea(const Box& a, const Box& b);
// Intersection over union; 0 when either box is empty.
double IoU(const Box& a, const Box& b);
// Intersection over the smaller box's area (1 when one box holds the other);
// 0 when either box is empty.
double IntersectionOverSmaller(const Box& a, const Box& b);
// Smallest axis-aligned box holding all points (empty box for no points).
Box BoundingBox(const std::vector<cv::Point2d>& points);
Box Intersect(const Box& a, const Box& b);
Box Pad(const Box& b, double margin);

// A rectangle of `length` along `angle_rad` (the direction of motion,
// atan2(vy, vx) in image coordinates, y down) and `width` across it.
struct OrientedBox {
  cv::Point2d center;
  double length = 0;
  double width = 0;
  double angle_rad = 0;

  // Unit vector along the length (direction of motion) and across it.
  cv::Point2d axis() const;
  cv::Point2d normal() const;
  std::array<cv::Point2d, 4> Corners() const;
  // Axis-aligned hull of the corners.
  Box Hull() const;
  bool Contains(cv::Point2d p, double tolerance = 1e-9) const;
};

// Smallest oriented box with long axis along `angle_rad` holding `points`.
OrientedBox OrientedBoundingBox(const std::vector<cv::Point2d>& points, double angle_rad);

// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

}  // namespace aerostack
