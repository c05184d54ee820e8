#include "aerostack/evaluation/metrics.h"

// GCC 12 reports a false -Wrestrict inside the std::string concatenation of
// OptionSet::AddEnum's lambdas (GCC bug 105329), instantiated here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <algorithm>

#include "aerostack/util/hungarian.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {

std::string_view ToString(DncOverlap mode) {
  switch (mode) {
    case DncOverlap::kKernel:
      return "kernel";
    case DncOverlap::kAny:
      return "any";
  }
  return "kernel";
}

bool FromString(std::string_view text, DncOverlap* mode) {
  return EnumFromString(text, {DncOverlap::kKernel, DncOverlap::kAny}, mode);
}

std::string_view ToString(ModpConvention convention) {
  switch (convention) {
    case ModpConvention::kF4de:
      return "f4de";
    case ModpConvention::kClear:
      return "clear";
  }
  return "f4de";
}

bool FromString(std::string_view text, ModpConvention* convention) {
  return EnumFromString(text, {ModpConvention::kF4de, ModpConvention::kClear}, convention);
}

void EvaluationOptions::DescribeFields(OptionSet* set) {
  set->Add("iou_threshold", &iou_threshold,
           "minimum IoU of a true-positive pair (ratio); the paper uses 0.1", Range{1e-6, 1.0});
  set->AddEnum("dnc_overlap", &dnc_overlap,
               "when an unmatched detection is excused by a do-not-care object: kernel = IoU >= "
               "iou_threshold, any = any overlap",
               {DncOverlap::kKernel, DncOverlap::kAny});
  set->AddEnum("modp_convention", &modp_convention,
               "N-MODP over frames without matches: f4de = skip them, clear = count them as 0",
               {ModpConvention::kF4de, ModpConvention::kClear});
  set->Add("first_frame", &first_frame, "first evaluated frame (0-based, inclusive)",
           Range{0, 1e9});
  set->Add("last_frame", &last_frame,
           "last evaluated frame (0-based, inclusive); -1 = the last ground-truth frame",
           Range{-1, 1e9});
  set->Add("border_px", &border_px,
           "false positives this close to the image border are also counted as border FPs, px",
           Range{0.0, 1e6});
}

void EvaluationOptions::Check() const {
  CheckFields(*this);
  if (last_frame >= 0) {
    CheckOption(last_frame >= first_frame, kSection, "last_frame", last_frame,
                "must be >= evaluation.first_frame or -1");
  }
}

double FrameMatch::iou_sum() const {
  double sum = 0.0;
  for (const auto& m : matches) sum += m.iou;
  return sum;
}

double FrameMatch::modp() const { return matches.empty() ? 0.0 : iou_sum() / matches.size(); }

FrameMatch MatchFrame(const EvaluationOptions& options, int frame, const std::vector<GtObject>& gt,
                      const std::vector<Box>& detections, const Box& image) {
  options.Check();
  FrameMatch out;
  out.frame = frame;
  out.num_det = static_cast<int>(detections.size());
  std::vector<int> cared, dco;
  for (int i = 0; i < static_cast<int>(gt.size()); ++i) {
    (gt[i].consider ? cared : dco).push_back(i);
  }
  out.num_gt = static_cast<int>(cared.size());
  out.num_dco = static_cast<int>(dco.size());

  const int rows = out.num_gt, cols = out.num_det;
  std::vector<double> iou(static_cast<size_t>(rows) * cols);
  std::vector<char> allowed(iou.size());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const size_t k = static_cast<size_t>(r) * cols + c;
      iou[k] = IoU(gt[cared[r]].box, detections[c]);
      allowed[k] = iou[k] >= options.iou_threshold;
    }
  }
  std::vector<char> gt_matched(rows, 0), det_matched(cols, 0);
  for (const AssignmentPair& p : MaxWeightAssignment(iou, allowed, rows, cols)) {
    out.matches.push_back({cared[p.row], p.col, iou[static_cast<size_t>(p.row) * cols + p.col]});
    gt_matched[p.row] = 1;
    det_matched[p.col] = 1;
  }
  for (int r = 0; r < rows; ++r)
    if (!gt_matched[r]) out.missed_gt.push_back(cared[r]);
  for (int c = 0; c < cols; ++c) {
    if (det_matched[c]) continue;
    const bool excused = std::any_of(dco.begin(), dco.end(), [&](int i) {
      return options.dnc_overlap == DncOverlap::kAny
                 ? IntersectionArea(gt[i].box, detections[c]) > 0.0
                 : IoU(gt[i].box, detections[c]) >= options.iou_threshold;
    });
    (excused ? out.excused : out.false_positives).push_back(c);
  }
  for (int c = 0; c < cols; ++c) {
    if (GtCentresInside(detections[c], gt).size() >= 2) out.merged.push_back(c);
  }
  for (int r = 0; r < rows; ++r) {
    const Box& g = gt[cared[r]].box;
    const auto inside = std::count_if(detections.begin(), detections.end(),
                                      [&](const Box& d) { return g.Contains(d.center()); });
    if (inside >= 2) out.split.push_back(cared[r]);
  }
  if (image.area() > 0) {
    const double b = options.border_px;
    for (int c : out.false_positives) {
      const Box& d = detections[c];
      if (d.x <= image.x + b || d.y <= image.y + b || d.right() >= image.right() - b ||
          d.bottom() >= image.bottom() - b) {
        out.border_false_positives.push_back(c);
      }
    }
  }
  return out;
}

std::vector<int> GtCentresInside(const Box& box, const std::vector<GtObject>& gt) {
  std::vector<int> inside;
  for (size_t i = 0; i < gt.size(); ++i) {
    if (gt[i].consider && box.Contains(gt[i].box.center())) inside.push_back(static_cast<int>(i));
  }
  return inside;
}

double Precision(long long tp, long long fp) {
  return tp + fp > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 1.0;
}

double Recall(long long tp, long long fn) {
  return tp + fn > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 1.0;
}

double FScore(double precision, double recall) {
  return precision + recall > 0 ? 2.0 * precision * recall / (precision + recall) : 0.0;
}

double NModa(long long tp, long long fp, long long fn) {
  return 1.0 - static_cast<double>(fp + fn) / static_cast<double>(std::max(tp + fn, 1LL));
}

void EvaluationAccumulator::Add(const FrameMatch& frame) {
  tp_ += frame.tp();
  fp_ += frame.fp();
  fn_ += frame.fn();
  excused_ += static_cast<long long>(frame.excused.size());
  merged_ += static_cast<long long>(frame.merged.size());
  split_ += static_cast<long long>(frame.split.size());
  border_fp_ += static_cast<long long>(frame.border_false_positives.size());
  ++frames_;
  if (!frame.matches.empty()) {
    ++frames_with_matches_;
    modp_sum_ += frame.modp();
  }
}

void EvaluationAccumulator::Merge(const EvaluationAccumulator& other) {
  tp_ += other.tp_;
  fp_ += other.fp_;
  fn_ += other.fn_;
  excused_ += other.excused_;
  merged_ += other.merged_;
  split_ += other.split_;
  border_fp_ += other.border_fp_;
  frames_ += other.frames_;
  frames_with_matches_ += other.frames_with_matches_;
  modp_sum_ += other.modp_sum_;
}

EvaluationResult EvaluationAccumulator::Result(ModpConvention convention) const {
  EvaluationResult r;
  r.tp = tp_;
  r.fp = fp_;
  r.fn = fn_;
  r.dnc_excused = excused_;
  r.merged = merged_;
  r.split = split_;
  r.border_fp = border_fp_;
  r.frames = frames_;
  r.frames_with_matches = frames_with_matches_;
  r.precision = Precision(tp_, fp_);
  r.recall = Recall(tp_, fn_);
  r.f_score = FScore(r.precision, r.recall);
  r.n_moda = NModa(tp_, fp_, fn_);
  r.n_modp_f4de = frames_with_matches_ > 0 ? modp_sum_ / frames_with_matches_ : 0.0;
  r.n_modp_clear = frames_ > 0 ? modp_sum_ / frames_ : 0.0;
  r.modp_convention = convention;
  r.n_modp = convention == ModpConvention::kF4de ? r.n_modp_f4de : r.n_modp_clear;
  return r;
}

}  // namespace aerostack
