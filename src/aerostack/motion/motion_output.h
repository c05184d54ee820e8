// Outputs of the motion stage for inspection: the paper's Fig. 3 view and the
// estimated homographies in the simulator's file format (io/homography_io.h).
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>

#include "aerostack/motion/motion_types.h"

namespace aerostack {

// Draws the paper's Fig. 3 view onto a BGR copy of `gray`: stationary
// features red, motion vectors yellow (arrows over the last
// `arrow_frames` frames of residual motion, ending at the feature), cluster
// boxes cyan.
void DrawMotionOverlay(const cv::Mat& gray, const MotionFrame& motion, cv::Mat* bgr,
                       double arrow_frames = 10.0);

// Writes DrawMotionOverlay to `path` (format by extension). Throws
// aerostack::Error naming the path if it cannot be written.
void WriteMotionOverlay(const std::string& path, const cv::Mat& gray, const MotionFrame& motion);

// This frame's H_curr_from_prev if registered, the identity for frame 0 (no
// previous frame, as in the simulator's files) and all zeros for any other
// unregistered frame.
Homography EstimatedHomography(const MotionFrame& motion);
// EstimatedHomography as one line "frame h11 .. h33".
std::string FormatEstimatedHomographyLine(const MotionFrame& motion);

}  // namespace aerostack
