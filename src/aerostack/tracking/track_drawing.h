// Track ids and trails drawn into the annotated video: each confirmed track's
// recent centres as a polyline and its id beside the newest one, in a colour
// chosen by the id.
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

#include "aerostack/tracking/tracker.h"

namespace aerostack {

void DrawTracks(const std::vector<TrackTrail>& trails, cv::Mat* bgr);

}  // namespace aerostack
