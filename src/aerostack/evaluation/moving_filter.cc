#include "aerostack/evaluation/moving_filter.h"

#include <fmt/core.h>

#include <cmath>
#include <optional>
#include <vector>

#include "aerostack/geometry/ground_speed.h"
#include "aerostack/io/homography_io.h"
#include "aerostack/util/options.h"

namespace aerostack {

void MovingFilterOptions::DescribeFields(OptionSet* set) {
  set->Add("min_speed_kmh", &min_speed_kmh, "slowest ground speed that counts as moving, km/h",
           Range{0.0, 1000.0});
  set->Add("window_frames", &window_frames, "frames over which the speed is measured",
           Range{2, 10000});
  set->Add("gsd_m_per_px", &gsd_m_per_px, "ground sampling distance, m/px", Range{0.01, 10.0});
  set->Add("fps", &fps, "frame rate, Hz", Range{1.0, 1000.0});
}

void MovingFilterOptions::Check() const { CheckFields(*this); }

MovingFilterResult MarkStationaryDoNotCare(const std::map<int, Homography>& H_curr_from_prev,
                                           const MovingFilterOptions& options, GroundTruth* gt) {
  options.Check();
  // id -> frame -> indices into gt->objects (an id listed twice in one
  // frame takes its first box as the track's position).
  std::map<int, std::map<int, std::vector<size_t>>> tracks;
  for (size_t i = 0; i < gt->objects.size(); ++i) {
    tracks[gt->objects[i].id][gt->objects[i].frame].push_back(i);
  }
  const int half = options.window_frames / 2;
  const double kmh_per_px_frame = KmhPerPxPerFrame(options.gsd_m_per_px, options.fps);
  auto centre = [gt](const std::vector<size_t>& boxes) {
    return gt->objects[boxes[0]].box.center();
  };
  MovingFilterResult result;
  std::vector<size_t> slow;
  for (const auto& [id, frames] : tracks) {
    for (const auto& [t, boxes] : frames) {
      const auto first = frames.lower_bound(t - half);
      const auto last = std::prev(frames.upper_bound(t + half));
      const int a = first->first, b = last->first;
      std::optional<double> speed_kmh;
      if (b - a >= half) {
        if (auto mapped = MapThroughChain(H_curr_from_prev, centre(first->second), a, b)) {
          const cv::Point2d d = centre(last->second) - *mapped;
          speed_kmh = std::hypot(d.x, d.y) / (b - a) * kmh_per_px_frame;
        }
      }
      for (size_t i : boxes) {
        if (!gt->objects[i].consider) continue;
        if (!speed_kmh) {
          ++result.unknown;
        } else if (*speed_kmh < options.min_speed_kmh) {
          slow.push_back(i);
        }
      }
    }
  }
  for (size_t i : slow) gt->objects[i].consider = false;
  result.marked = static_cast<long long>(slow.size());
  return result;
}

std::string FormatMovingFilterLine(const MovingFilterOptions& options,
                                   const MovingFilterResult& result) {
  return fmt::format(
      "ground truth: {} boxes slower than {:g} km/h (over {} frames at {:g} m/px, {:g} Hz) are "
      "do-not-care; {} boxes of unknown speed still count",
      result.marked, options.min_speed_kmh, options.window_frames, options.gsd_m_per_px,
      options.fps, result.unknown);
}

}  // namespace aerostack
