// Test and benchmark helper (no algorithm): motion frames built from known
// vehicle motion instead of from motion detection, so that the stacking stage
// can be checked on its own. Clusters are given the statistics motion
// detection gives them (METHOD.md item 3): the members' box padded by 2 px,
// the oriented box along the motion, and the ROI = that oriented box extended
// by `roi_along_px` forward and backward and `roi_across_px` to each side.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "aerostack/geometry/box.h"
#include "aerostack/motion/motion_types.h"
#include "aerostack/simulation/simulator.h"

namespace aerostack::testing {

// Fills the geometry of `cluster` from the positions of its vectors `points`
// and the motion direction; velocity and members are the caller's.
inline void SetClusterGeometry(const std::vector<cv::Point2d>& points, double direction_rad,
                               double roi_along_px, double roi_across_px, MotionCluster* cluster) {
  cluster->box = Pad(BoundingBox(points), 2.0);
  cluster->oriented = OrientedBoundingBox(points, direction_rad);
  cluster->roi = cluster->oriented;
  cluster->roi.length += 2 * roi_along_px;
  cluster->roi.width += 2 * roi_across_px;
  cluster->roi_box = cluster->roi.Hull();
}

// Simulated objects that make good motion clusters: moving, scored, and at
// least 95 % visible.
inline bool UsableForMotion(const SimulatedObject& o) {
  return o.moving && o.gt.consider && o.body_pixels > 0 &&
         o.visible_pixels >= 0.95 * o.body_pixels && o.body_polygon.size() >= 3;
}

// The motion frame of a simulated frame from its exact ground truth: for
// every usable object, one cluster of 9 motion vectors at fixed body points
// (a 3 x 3 grid over 70 % of the length and 60 % of the width, track ids
// object id * 100 + k) with the object's exact velocity.
inline MotionFrame MotionFrameFromGroundTruth(const SimulatedFrame& f) {
  constexpr int kPointsPerVehicle = 9;
  MotionFrame m;
  m.frame_index = f.index;
  m.registered = true;
  m.H_curr_from_prev = f.H_curr_from_prev;
  for (const SimulatedObject& o : f.objects) {
    if (!UsableForMotion(o)) continue;
    const OrientedBox body = OrientedBoundingBox(o.body_polygon, o.heading_rad);
    const cv::Point2d d(std::cos(o.heading_rad), std::sin(o.heading_rad)), n(-d.y, d.x);
    MotionCluster c;
    std::vector<cv::Point2d> points;
    for (int k = 0; k < kPointsPerVehicle; ++k) {
      const double along = (k / 3 - 1) * 0.35 * body.length,
                   across = (k % 3 - 1) * 0.3 * body.width;
      MotionVector v;
      v.track_id = static_cast<int64_t>(o.gt.id) * 100 + k;
      v.position = body.center + along * d + across * n;
      v.velocity = o.velocity_px;
      v.direction_rad = o.heading_rad;
      v.track_length = 10;
      v.cluster = static_cast<int>(m.clusters.size());
      c.members.push_back(static_cast<int>(m.vectors.size()));
      points.push_back(v.position);
      m.vectors.push_back(v);
    }
    c.velocity = o.velocity_px;
    c.direction_rad = o.heading_rad;
    SetClusterGeometry(points, o.heading_rad, 8, 3, &c);
    m.clusters.push_back(c);
  }
  return m;
}

}  // namespace aerostack::testing
