#include "aerostack/evaluation/track_speed.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "aerostack/io/homography_io.h"

namespace aerostack {

TrackSpeedResult CompareTrackSpeeds(const EvaluationOptions& options, const GroundTruth& gt,
                                    const std::vector<FrameDetections>& detections,
                                    const std::vector<TrackSummary>& tracks,
                                    const std::map<int, Homography>& H_curr_from_prev,
                                    const TrackSpeedOptions& speed) {
  const std::map<int, std::vector<GtObject>> gt_by_frame = gt.ByFrame();
  // (track id, gt id) -> frames mapped together.
  std::map<int, std::map<int, int>> votes;
  const std::vector<GtObject> none;
  for (const FrameDetections& fd : detections) {
    std::vector<Box> boxes;
    std::vector<int> ids;
    for (const Detection& d : fd.detections) {
      if (d.id < 0) continue;
      boxes.push_back(d.box);
      ids.push_back(d.id);
    }
    const auto g = gt_by_frame.find(fd.frame);
    if (boxes.empty() || g == gt_by_frame.end()) continue;
    const FrameMatch m = MatchFrame(options, fd.frame, g->second, boxes);
    for (const MatchedPair& p : m.matches) ++votes[ids[p.det]][g->second[p.gt].id];
  }
  // gt id -> frame -> centre.
  std::map<int, std::map<int, cv::Point2d>> centres;
  for (const GtObject& o : gt.objects) {
    if (o.visibility >= speed.gt_min_visibility) centres[o.id][o.frame] = o.box.center();
  }

  const int step = std::max(1, static_cast<int>(std::lround(speed.gt_step_s * speed.fps)));
  TrackSpeedResult r;
  double sum = 0, sum_rel = 0, sum_abs_rel = 0;
  for (const TrackSummary& t : tracks) {
    if (t.duration_s < speed.min_duration_s) {
      ++r.shorter;
      continue;
    }
    const auto v = votes.find(t.id);
    int gt_id = -1, best = 0;
    if (v != votes.end()) {
      for (const auto& [id, n] : v->second) {
        if (n > best) {
          best = n;
          gt_id = id;
        }
      }
    }
    double path_px = 0;
    int steps = 0;
    if (gt_id >= 0) {
      const std::map<int, cv::Point2d>& c = centres[gt_id];
      const auto end = c.upper_bound(t.last_frame);
      for (auto a = c.lower_bound(t.first_frame), b = a; a != end; a = b) {
        b = c.lower_bound(a->first + step);
        if (b == c.end() || b->first > t.last_frame) b = std::prev(end);
        if (b->first <= a->first) break;
        const auto p = MapThroughChain(H_curr_from_prev, a->second, a->first, b->first);
        if (!p) continue;
        path_px += std::hypot(b->second.x - p->x, b->second.y - p->y);
        steps += b->first - a->first;
      }
    }
    if (steps == 0 || path_px <= 0) {
      ++r.unmatched;
      continue;
    }
    TrackSpeedRow row;
    row.track_id = t.id;
    row.gt_id = gt_id;
    row.duration_s = t.duration_s;
    row.speed_kmh = t.mean_speed_kmh;
    row.gt_speed_kmh = path_px * speed.gsd_m_per_px / (steps / speed.fps) * 3.6;
    const double err = std::abs(row.speed_kmh - row.gt_speed_kmh);
    const double rel = (row.speed_kmh - row.gt_speed_kmh) / row.gt_speed_kmh;
    sum += err;
    sum_rel += rel;
    sum_abs_rel += std::abs(rel);
    r.max_abs_kmh = std::max(r.max_abs_kmh, err);
    r.max_abs_relative = std::max(r.max_abs_relative, std::abs(rel));
    r.rows.push_back(row);
  }
  if (!r.rows.empty()) {
    const double n = static_cast<double>(r.rows.size());
    r.mae_kmh = sum / n;
    r.mean_relative = sum_rel / n;
    r.mean_abs_relative = sum_abs_rel / n;
  }
  return r;
}

std::string FormatTrackSpeedLine(const TrackSpeedOptions& speed, const TrackSpeedResult& r) {
  return fmt::format(
      "track speed: {} tracks >= {:g} s against ground truth, MAE {:.2f} km/h (max {:.2f}), "
      "relative error mean {:+.1f} %, mean |.| {:.1f} % (max {:.1f} %); {} shorter, {} without "
      "a gt object",
      r.rows.size(), speed.min_duration_s, r.mae_kmh, r.max_abs_kmh, 100 * r.mean_relative,
      100 * r.mean_abs_relative, 100 * r.max_abs_relative, r.shorter, r.unmatched);
}

}  // namespace aerostack
