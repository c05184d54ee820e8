#include "aerostack/evaluation/frame_times.h"

#include <fmt/core.h>

#include <cmath>
#include <map>
#include <string>

#include "aerostack/util/error.h"

namespace aerostack {

void RenumberFramesByTime(double fps, const std::string& source,
                          std::vector<FrameDetections>* detections,
                          std::vector<TrackSummary>* tracks) {
  AEROSTACK_CHECK(detections != nullptr);
  if (!(fps > 0) || !std::isfinite(fps)) {
    throw Error(fmt::format("frame rate must be > 0 to renumber frames by time, got {}", fps));
  }
  std::map<int, int> gt_frame;   // run frame -> ground-truth frame
  std::map<int, int> run_frame;  // the inverse, to find collisions
  for (FrameDetections& fd : *detections) {
    if (fd.time_s < 0) {
      throw Error(
          fmt::format("{}: frame {} has no time (t_s); renumbering by time needs the "
                      "JSON Lines output of a run",
                      source, fd.frame));
    }
    const int g = static_cast<int>(std::lround(fd.time_s * fps));
    const auto [it, fresh] = run_frame.emplace(g, fd.frame);
    if (!fresh && it->second != fd.frame) {
      throw Error(fmt::format("{}: frames {} and {} both fall on ground-truth frame {} at {:g} Hz",
                              source, it->second, fd.frame, g, fps));
    }
    gt_frame[fd.frame] = g;
    fd.frame = g;
  }
  if (tracks == nullptr) return;
  for (TrackSummary& t : *tracks) {
    for (int* f : {&t.first_frame, &t.last_frame}) {
      const auto it = gt_frame.find(*f);
      if (it == gt_frame.end()) {
        throw Error(fmt::format("{}: track {} has frame {}, which the detections do not list",
                                source, t.id, *f));
      }
      *f = it->second;
    }
  }
}

}  // namespace aerostack
