#include "aerostack/evaluation/score_sweep.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

std::vector<FrameDetections> AtLeast(const std::vector<FrameDetections>& detections,
                                     double threshold) {
  std::vector<FrameDetections> out;
  out.reserve(detections.size());
  for (const FrameDetections& f : detections) {
    FrameDetections g{f.frame, {}};
    for (const Detection& d : f.detections) {
      if (d.score >= threshold) g.detections.push_back(d);
    }
    out.push_back(std::move(g));
  }
  return out;
}

std::vector<std::string> SplitOn(const std::string& text, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  for (size_t end; (end = text.find(sep, start)) != std::string::npos; start = end + 1) {
    out.push_back(text.substr(start, end - start));
  }
  out.push_back(text.substr(start));
  return out;
}

bool InFold(int frame, int block_frames, int fold) {
  return (frame / block_frames) % 2 == fold;
}

// One number of the list; io's parser gives the message.
double ParseValue(const std::string& item, const std::string& flag, const std::string& whole) {
  return ParseNumber(Trim(item), fmt::format("{} \"{}\"", flag, whole), "threshold");
}

}  // namespace

std::vector<ScoreSweepRow> SweepScoreThreshold(const EvaluationOptions& options,
                                               const GroundTruth& gt,
                                               const std::vector<FrameDetections>& detections,
                                               const std::vector<double>& thresholds) {
  std::vector<ScoreSweepRow> rows;
  for (double t : thresholds) {
    const std::vector<FrameDetections> above = AtLeast(detections, t);
    const SequenceEvaluation e = EvaluateSequence(options, gt, above);
    long long kept = 0;  // scored detections: those inside the evaluated range
    for (const FrameDetections& f : above) {
      if (f.frame >= e.first_frame && f.frame <= e.last_frame) kept += f.detections.size();
    }
    ScoreSweepRow row;
    row.threshold = t;
    row.result = e.result;
    row.detections_per_frame =
        e.result.frames > 0 ? static_cast<double>(kept) / static_cast<double>(e.result.frames) : 0;
    rows.push_back(row);
  }
  return rows;
}

std::vector<FoldCalibration> CalibrateThresholdTwoFold(
    const EvaluationOptions& options, const GroundTruth& gt,
    const std::vector<FrameDetections>& detections, const std::vector<double>& thresholds,
    int block_frames, double target_recall) {
  if (block_frames < 1) throw Error(fmt::format("fold blocks of {} frames: must be >= 1", block_frames));
  if (!(target_recall > 0 && target_recall <= 1)) {
    throw Error(fmt::format("target recall {}: must be in (0, 1]", target_recall));
  }
  std::vector<double> sorted = thresholds;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  // Each fold's ground truth and detections; the other fold's frames hold
  // neither, so they add nothing to the counts.
  GroundTruth fold_gt[2];
  std::vector<FrameDetections> fold_det[2];
  for (int k = 0; k < 2; ++k) {
    for (const GtObject& o : gt.objects) {
      if (InFold(o.frame, block_frames, k)) fold_gt[k].objects.push_back(o);
    }
    for (const FrameDetections& f : detections) {
      if (InFold(f.frame, block_frames, k)) fold_det[k].push_back(f);
    }
  }
  std::vector<FoldCalibration> out;
  for (int k = 0; k < 2; ++k) {
    FoldCalibration c;
    c.fold = k;
    for (double t : sorted) {  // highest first
      const ScoreSweepRow row = SweepScoreThreshold(options, fold_gt[k], fold_det[k], {t})[0];
      if (row.result.recall >= target_recall) {
        c.found = true;
        c.threshold = t;
        c.calibration = row.result;
        c.held_out = SweepScoreThreshold(options, fold_gt[1 - k], fold_det[1 - k], {t})[0].result;
        break;
      }
    }
    out.push_back(c);
  }
  return out;
}

std::vector<double> ParseThresholdList(const std::string& text, const std::string& flag) {
  constexpr size_t kMaxValues = 10000;
  std::vector<double> out;
  if (text.find(':') != std::string::npos) {
    const std::vector<std::string> parts = SplitOn(text, ':');
    if (parts.size() != 3) throw Error(fmt::format("{} \"{}\": expected A:B:STEP", flag, text));
    const double a = ParseValue(parts[0], flag, text), b = ParseValue(parts[1], flag, text),
                 step = ParseValue(parts[2], flag, text);
    if (!(step > 0)) throw Error(fmt::format("{} \"{}\": STEP must be > 0", flag, text));
    if (b < a) throw Error(fmt::format("{} \"{}\": B is below A", flag, text));
    if ((b - a) / step + 1 > kMaxValues) {
      throw Error(fmt::format("{} \"{}\": more than {} thresholds", flag, text, kMaxValues));
    }
    const long long n = static_cast<long long>(std::floor((b - a) / step + 1e-9));
    for (long long i = 0; i <= n; ++i) out.push_back(a + static_cast<double>(i) * step);
  } else {
    for (const std::string& item : SplitOn(text, ',')) out.push_back(ParseValue(item, flag, text));
    if (out.size() > kMaxValues) {
      throw Error(fmt::format("{} \"{}\": more than {} thresholds", flag, text, kMaxValues));
    }
  }
  if (out.empty()) throw Error(fmt::format("{} \"{}\": no threshold given", flag, text));
  return out;
}

std::string FormatScoreSweep(const std::vector<ScoreSweepRow>& rows) {
  std::string s = fmt::format("{:>10} {:>8} {:>8} {:>8} {:>9} {:>7} {:>7} {:>10}\n", "threshold",
                              "TP", "FP", "FN", "precision", "recall", "f-score", "det/frame");
  for (const ScoreSweepRow& r : rows) {
    s += fmt::format("{:>10.3f} {:>8} {:>8} {:>8} {:>9.3f} {:>7.3f} {:>7.3f} {:>10.2f}\n",
                     r.threshold, r.result.tp, r.result.fp, r.result.fn, r.result.precision,
                     r.result.recall, r.result.f_score, r.detections_per_frame);
  }
  return s;
}

std::string FormatFoldCalibration(const std::vector<FoldCalibration>& folds, int block_frames,
                                  double target_recall) {
  std::string s;
  for (const FoldCalibration& c : folds) {
    const char* which = c.fold == 0 ? "even" : "odd";
    if (!c.found) {
      s += fmt::format("fold {} ({} blocks of {} frames): no swept threshold reaches recall {:.3f}\n",
                       c.fold, which, block_frames, target_recall);
      continue;
    }
    s += fmt::format(
        "fold {} ({} blocks of {} frames): threshold {:.3f} gives recall {:.3f} there; on the "
        "other fold recall {:.3f}, precision {:.3f}\n",
        c.fold, which, block_frames, c.threshold, c.calibration.recall, c.held_out.recall,
        c.held_out.precision);
  }
  return s;
}

}  // namespace aerostack
