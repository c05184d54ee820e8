// Data produced by independent motion detection (paper Sec. 3.2) and consumed
// by detection, stacking and the pipeline.
//
// Coordinates are pixels of the current frame. Velocities are residual
// (object) velocities with the camera motion removed, in px/frame:
//   v = (p_t - H_{t<-t-n} * p_{t-n}) / n
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/types.hpp>

#include "aerostack/geometry/box.h"
#include "aerostack/geometry/homography.h"

namespace aerostack {

// A feature track that does not fit the camera motion.
struct MotionVector {
  int64_t track_id = -1;        // stable across frames while the track lives
  cv::Point2d position;         // current frame, px
  cv::Point2d velocity;         // residual velocity, px/frame
  double direction_rad = 0;     // motion direction, smoothed with the cluster's
  int track_length = 0;         // frames the track has been followed
  int cluster = -1;             // index into MotionFrame::clusters, -1 if none
};

// Single-linkage cluster of motion vectors (position and velocity).
struct MotionCluster {
  std::vector<int> members;     // indices into MotionFrame::vectors
  Box box;                      // axis-aligned box of member positions (padded)
  cv::Point2d velocity;         // component-wise median of member velocities
  double direction_rad = 0;     // atan2 of `velocity`
  OrientedBox oriented;         // oriented box of the members along direction
  OrientedBox roi;              // motion ROI: `oriented` extended along motion
  Box roi_box;                  // axis-aligned hull of `roi`, clipped to the frame
};

struct MotionFrame {
  int frame_index = 0;
  bool registered = false;               // false: no trustworthy camera motion
  Homography H_curr_from_prev = Homography::eye();
  std::vector<cv::Point2d> stationary;   // tracked features that fit the camera motion
  std::vector<MotionVector> vectors;
  std::vector<MotionCluster> clusters;
  // Registration figures of this frame (0 when not registered).
  int tracked_features = 0;       // tracks that survived KLT + forward-backward check
  int homography_inliers = 0;
  double median_residual_px = 0;  // median reprojection error of the inliers
  int parallax_rejected = 0;      // residuals taken for static 3D structure (motion_detector.h)
};

}  // namespace aerostack
