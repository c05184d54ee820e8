// Restricts scoring to frames in which a ground-truth object moves.
//
// EgTest01 is scored "over frames where it moves": its labelled car
// stops near the end, and a detector of moving objects is not asked to find
// it there. Ground truth that labels an object whether or not it moves gets
// its stationary boxes marked do-not-care (metrics.h): they count neither as
// objects nor as misses, and a detection on them is excused.
//
// Ground speed of object `id` at frame t: its box centre at frame a (the
// earliest frame of the id in [t - window/2, t]) mapped through the chained
// camera homographies H_curr_from_prev (a+1 .. b) to frame b (the latest
// frame of the id in [t, t + window/2]), compared with its centre at b:
//   speed = |c_b - H_b<-a c_a| / (b - a) * gsd * fps * 3.6   km/h.
// The box is marked when speed < min_speed_kmh. The speed is unknown, and
// the box left as it is, when b - a < window/2 (the id is seen too briefly)
// or a homography of the chain is missing, zero (unregistered) or maps the
// centre to infinity.
#pragma once

#include <map>
#include <string>

#include "aerostack/geometry/homography.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

class OptionSet;

struct MovingFilterOptions {
  static constexpr const char* kSection = "moving_filter";
  // Slowest ground speed that counts as moving; the motion stage's default
  // motion.min_speed_kmh, below which no motion vector is made.
  double min_speed_kmh = 5.0;
  // Frames over which the speed is measured, centred on the frame [GUESS:
  // 1 s at 25 Hz, long enough that a 1 px jitter of hand-made boxes is
  // ~0.9 km/h at 0.25 m/px].
  int window_frames = 25;
  double gsd_m_per_px = 0.3;
  double fps = 25.0;
  void DescribeFields(OptionSet* set);
  // Throws aerostack::Error naming the bad value (ranges of DescribeFields).
  void Check() const;
};

struct MovingFilterResult {
  long long marked = 0;   // considered boxes made do-not-care (too slow)
  long long unknown = 0;  // considered boxes whose speed could not be measured
};

// `H_curr_from_prev[f]` maps frame f-1 to frame f (homography_io.h).
MovingFilterResult MarkStationaryDoNotCare(const std::map<int, Homography>& H_curr_from_prev,
                                           const MovingFilterOptions& options, GroundTruth* gt);

// "ground truth: N boxes slower than V km/h ... do not count" for reports.
std::string FormatMovingFilterLine(const MovingFilterOptions& options,
                                   const MovingFilterResult& result);

}  // namespace aerostack
