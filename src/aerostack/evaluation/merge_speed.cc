#include "aerostack/evaluation/merge_speed.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>

#include "aerostack/util/error.h"

namespace aerostack {

long long MergeSpeedBins::total() const {
  long long n = unknown;
  for (long long c : counts) n += c;
  return n;
}

MergeSpeedBins BinMergedBySpeed(const EvaluationOptions& options, const GroundTruth& gt,
                                const std::vector<FrameDetections>& detections,
                                const std::vector<double>& edges, int window) {
  for (size_t i = 0; i < edges.size(); ++i) {
    if (!(std::isfinite(edges[i]) && edges[i] > 0 && (i == 0 || edges[i] > edges[i - 1]))) {
      throw Error(
          fmt::format("merged-speed bin edge {}: edges must be positive and ascending", edges[i]));
    }
  }
  if (window < 1 || window > 10000) {
    throw Error(fmt::format("merged-speed window {}: must be in [1, 10000] frames", window));
  }
  MergeSpeedBins bins;
  bins.edges = edges;
  bins.counts.assign(edges.size() + 1, 0);

  std::map<std::pair<int, int>, cv::Point2d> centre;  // (id, frame) -> box centre
  for (const GtObject& o : gt.objects) centre[{o.id, o.frame}] = o.box.center();
  auto velocity = [&](int id, int frame) -> std::optional<cv::Point2d> {
    const auto before = centre.find({id, frame - window});
    const auto after = centre.find({id, frame + window});
    if (before == centre.end() || after == centre.end()) return std::nullopt;
    return (after->second - before->second) * (0.5 / window);
  };

  std::map<int, std::vector<Box>> boxes;
  for (const FrameDetections& f : detections) {
    for (const Detection& d : f.detections) boxes[f.frame].push_back(d.box);
  }
  const int last = options.last_frame < 0 ? gt.MaxFrame() : options.last_frame;
  for (const auto& [frame, objects] : gt.ByFrame()) {
    if (frame < options.first_frame || frame > last) continue;
    const auto found = boxes.find(frame);
    if (found == boxes.end()) continue;
    for (const Box& box : found->second) {
      const std::vector<int> inside = GtCentresInside(box, objects);
      if (inside.size() < 2) continue;
      std::vector<cv::Point2d> v;
      for (int i : inside) {
        if (const auto vi = velocity(objects[i].id, frame)) v.push_back(*vi);
      }
      if (v.size() < inside.size()) {
        ++bins.unknown;
        continue;
      }
      double speed = 0;
      for (size_t a = 0; a < v.size(); ++a) {
        for (size_t b = a + 1; b < v.size(); ++b) speed = std::max(speed, cv::norm(v[a] - v[b]));
      }
      const size_t bin =
          static_cast<size_t>(std::upper_bound(edges.begin(), edges.end(), speed) - edges.begin());
      ++bins.counts[bin];
    }
  }
  return bins;
}

std::string FormatMergeSpeedBins(const MergeSpeedBins& bins, int window) {
  std::string s =
      fmt::format("merged detections by relative speed (px/frame, +-{} frames):", window);
  const std::vector<double>& e = bins.edges;
  for (size_t i = 0; i < bins.counts.size(); ++i) {
    std::string label;
    if (e.empty()) {
      label = "all";
    } else if (i == 0) {
      label = fmt::format("<{:g}", e[0]);
    } else if (i == e.size()) {
      label = fmt::format(">={:g}", e.back());
    } else {
      label = fmt::format("{:g}-{:g}", e[i - 1], e[i]);
    }
    s += fmt::format(" {} {},", label, bins.counts[i]);
  }
  return s + fmt::format(" unknown {}", bins.unknown);
}

}  // namespace aerostack
