#include "aerostack/evaluation/sequence_evaluation.h"

#include <algorithm>
#include <limits>
#include <map>

namespace aerostack {

SequenceEvaluation EvaluateSequence(const EvaluationOptions& options, const GroundTruth& gt,
                                    const std::vector<FrameDetections>& detections,
                                    bool keep_frames, const Box& image) {
  options.Check();
  SequenceEvaluation out;
  const std::map<int, std::vector<GtObject>> gt_by_frame = gt.ByFrame();
  int gt_first = 0, gt_last = -1;
  if (!gt_by_frame.empty()) {
    gt_first = gt_by_frame.begin()->first;
    gt_last = gt_by_frame.rbegin()->first;
  }
  out.gt_first_frame = gt_first;
  out.gt_last_frame = gt_last;
  out.first_frame = std::max(gt_first, options.first_frame);
  out.last_frame = options.last_frame >= 0 ? std::min(gt_last, options.last_frame) : gt_last;

  std::map<int, std::vector<Box>> det_by_frame;
  for (const FrameDetections& fd : detections) {
    if (fd.frame < gt_first || fd.frame > gt_last) {
      out.detections_outside_gt += static_cast<long long>(fd.detections.size());
      if (!fd.detections.empty()) ++out.detection_frames_outside_gt;
      continue;
    }
    if (fd.frame < out.first_frame || fd.frame > out.last_frame) continue;
    std::vector<Box>& boxes = det_by_frame[fd.frame];
    for (const Detection& d : fd.detections) boxes.push_back(d.box);
  }

  const std::vector<GtObject> no_gt;
  const std::vector<Box> no_det;
  for (int f = out.first_frame; f <= out.last_frame; ++f) {
    const auto g = gt_by_frame.find(f);
    const auto d = det_by_frame.find(f);
    FrameMatch match = MatchFrame(options, f, g == gt_by_frame.end() ? no_gt : g->second,
                                  d == det_by_frame.end() ? no_det : d->second, image);
    out.accumulator.Add(match);
    if (keep_frames) out.frames.push_back(std::move(match));
  }
  out.result = out.accumulator.Result(options.modp_convention);
  return out;
}

}  // namespace aerostack
