// Homography files: one line per frame, "frame h11 h12 h13 h21 h22 h23 h31
// h32 h33", mapping previous-frame pixels to this frame's pixels
// (x_curr = H_curr_from_prev * x_prev); frame 0 is the identity. Written by
// `aerostack simulate` (exact) and `aerostack detect --write-homographies`
// (estimated; an unregistered frame is written as all zeros).
#pragma once

#include <map>
#include <string>

#include "aerostack/geometry/homography.h"

namespace aerostack {

std::string FormatHomographyLine(int frame, const Homography& H_curr_from_prev);
// Frame -> H_curr_from_prev. Throws aerostack::Error naming file:line.
std::map<int, Homography> ReadHomographies(const std::string& path);

}  // namespace aerostack
