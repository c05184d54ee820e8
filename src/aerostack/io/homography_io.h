// Homography files: one line per frame, "frame h11 h12 h13 h21 h22 h23 h31
// h32 h33", mapping previous-frame pixels to this frame's pixels
// (x_curr = H_curr_from_prev * x_prev); frame 0 is the identity. Written by
// `aerostack simulate` (exact) and `aerostack detect --write-homographies`
// (estimated; an unregistered frame is written as all zeros).
#pragma once

#include <map>
#include <optional>
#include <string>

#include "aerostack/geometry/homography.h"

namespace aerostack {

std::string FormatHomographyLine(int frame, const Homography& H_curr_from_prev);
// Frame -> H_curr_from_prev. Throws aerostack::Error naming file:line.
std::map<int, Homography> ReadHomographies(const std::string& path);

// A usable camera motion: finite and not the all-zero line of an
// unregistered frame.
bool IsRegistered(const Homography& H_curr_from_prev);

// `p` in frame `from` carried to frame `to` (>= from) through the chain
// H_curr_from_prev[from + 1 .. to]; nullopt when a link is missing or not
// registered, or the point leaves the finite plane.
std::optional<cv::Point2d> MapThroughChain(const std::map<int, Homography>& H_curr_from_prev,
                                           cv::Point2d p, int from, int to);

}  // namespace aerostack
