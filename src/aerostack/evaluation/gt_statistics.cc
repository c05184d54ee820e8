#include "aerostack/evaluation/gt_statistics.h"

#include <fmt/core.h>

#include <algorithm>
#include <set>

#include "aerostack/util/error.h"

namespace aerostack {

GroundTruthStatistics ComputeGroundTruthStatistics(const GroundTruth& gt, double fps) {
  AEROSTACK_CHECK(fps > 0);
  GroundTruthStatistics s;
  s.fps = fps;
  std::set<int> ids, vehicle_ids, dnc_ids, frames;
  for (const GtObject& o : gt.objects) {
    frames.insert(o.frame);
    ids.insert(o.id);
    ++s.boxes;
    ++s.boxes_per_class[o.object_class];
    if (o.consider) {
      vehicle_ids.insert(o.id);
      ++s.vehicle_boxes;
    } else {
      dnc_ids.insert(o.id);
      ++s.dnc_boxes;
    }
  }
  if (!frames.empty()) {
    s.first_frame = *frames.begin();
    s.last_frame = *frames.rbegin();
    s.frames = s.last_frame - s.first_frame + 1;
  }
  s.annotated_frames = static_cast<int>(frames.size());
  s.duration_s = s.frames / fps;
  s.objects = static_cast<int>(ids.size());
  s.vehicle_objects = static_cast<int>(vehicle_ids.size());
  s.dnc_objects = static_cast<int>(dnc_ids.size());
  return s;
}

std::string FormatStatistics(const std::string& name, const GroundTruthStatistics& s) {
  std::string out = fmt::format("{}\n", name);
  auto row = [&out](const std::string& label, const std::string& value) {
    out += fmt::format("  {:<34} {:>10}\n", label, value);
  };
  row("Frames", fmt::format("{}", s.frames));
  row("  first..last frame (0-based)",
      s.frames > 0 ? fmt::format("{}..{}", s.first_frame, s.last_frame) : std::string("-"));
  row("  frames with boxes", fmt::format("{}", s.annotated_frames));
  row("Frame rate (Hz)", fmt::format("{:g}", s.fps));
  row("Duration (s)", fmt::format("{:.1f}", s.duration_s));
  row("GT moving objects", fmt::format("{}", s.objects));
  row("GT single detections", fmt::format("{}", s.boxes));
  row("Moving vehicles", fmt::format("{}", s.vehicle_objects));
  row("Vehicle single detections", fmt::format("{}", s.vehicle_boxes));
  row("Do-not-care objects", fmt::format("{}", s.dnc_objects));
  row("Do-not-care single detections", fmt::format("{}", s.dnc_boxes));
  for (const auto& [c, n] : s.boxes_per_class)
    row(fmt::format("  boxes of class {}", ToString(c)), fmt::format("{}", n));
  return out;
}

}  // namespace aerostack
