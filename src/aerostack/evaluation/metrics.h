// Detection metrics of the paper's Sec. 5 (Table 2): TP, FP, FN, precision,
// recall, f-score, N-MODA and N-MODP, as pinned down in METHOD.md item 1
// (Kasturi et al., TPAMI 31(2), 2009; NIST F4DE CLEAR07 scorer).
//
// Per frame t:
//  * Do-not-care objects (DCO: GtObject::consider == false, which the GT
//    reader also sets for non-vehicle classes) are set aside. They count
//    neither as objects nor as misses.
//  * The non-DCO GT boxes and all detections are mapped one-to-one so that
//    the total IoU of the mapped pairs is maximal (Hungarian, hungarian.h),
//    among pairs with IoU >= iou_threshold. Mapped pairs are TPs.
//  * Unmapped non-DCO GT boxes are misses (FN). An unmapped detection that
//    overlaps a DCO is excused (neither TP nor FP); any other is an FP.
//  * MODP(t) = mean raw IoU of the mapped pairs of frame t.
//  * A detection is *merged* when it contains the centres of two or more
//    non-DCO GT boxes of frame t (Box::Contains, half-open: x <= cx < x+w,
//    y <= cy < y+h), whether it is mapped or not. It counts vehicles that
//    segmentation or the detector fused into one box (overtaking, queues);
//    one merged box usually costs one TP and adds one FN per extra vehicle.
//    Not a paper metric; it is independent of the matching.
// Over a sequence (or pooled over sequences, summing counts and frames):
//  * P = TP/(TP+FP), R = TP/(TP+FN), f = 2PR/(P+R)   (micro-averaged)
//  * N-MODA = 1 - (FP+FN)/(TP+FN)   (c_m = c_f = 1; TP+FN = sum_t N_G(t))
//  * N-MODP (F4DE) = mean of MODP(t) over the frames with >= 1 mapped pair
//    (F4DE CLEARSequence.pm computeMODP, the default);
//    N-MODP (CLEAR) = sum_t MODP(t) / N_frames, MODP(t) = 0 for frames
//    without mapped pairs (CLEAR protocol notes), N_frames = every evaluated
//    frame.
// Empty denominators (documented values, never NaN):
//  * precision = 1 when TP+FP = 0 (no detection, so none was wrong);
//  * recall = 1 when TP+FN = 0 (nothing to find);
//  * f-score = 0 when P+R = 0;
//  * N-MODA = 1 - (FP+FN)/max(TP+FN, 1), i.e. 1 - FP when there is no GT
//    object (MODA is unbounded below, so FPs still lower it);
//  * N-MODP = 0 when no frame has a mapped pair (nothing was localised) or,
//    for CLEAR, when no frame was evaluated.
#pragma once

#include <string_view>
#include <vector>

#include "aerostack/geometry/box.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

class OptionSet;

// When an unmapped detection is excused by a do-not-care object.
enum class DncOverlap {
  kKernel,  // IoU with a DCO >= iou_threshold (F4DE with --bin --detthres)
  kAny,     // any overlap of positive area (F4DE's non-binary default)
};
std::string_view ToString(DncOverlap mode);
bool FromString(std::string_view text, DncOverlap* mode);

// How N-MODP treats frames without mapped pairs (see the header comment).
enum class ModpConvention { kF4de, kClear };
std::string_view ToString(ModpConvention convention);
bool FromString(std::string_view text, ModpConvention* convention);

struct EvaluationOptions {
  static constexpr const char* kSection = "evaluation";
  // Minimum IoU of a TP pair [PAPER Sec. 5: "overlap at least 10% w.r.t.
  // the IoU criterion"]. Pairs with IoU exactly at the threshold count.
  double iou_threshold = 0.1;
  // DCO excuse rule. Default kKernel: the same IoU test as for TPs, as
  // METHOD.md 1.3 pins down [GUESS: the paper only says "do not care"].
  DncOverlap dnc_overlap = DncOverlap::kKernel;
  // N-MODP convention reported as `n_modp` (both are always computed).
  // Default F4DE's, as METHOD.md 1.4 decides (negligible difference on the
  // paper's data, where almost every frame has 5-20 objects).
  ModpConvention modp_convention = ModpConvention::kF4de;
  // Evaluated frame range, 0-based and inclusive, intersected with the
  // ground truth's annotated range. last_frame = -1: up to the last GT frame.
  int first_frame = 0;
  int last_frame = -1;

  void DescribeFields(OptionSet* set);
  void Check() const;
};

struct MatchedPair {
  int gt = -1;   // index into the frame's GT vector
  int det = -1;  // index into the frame's detection vector
  double iou = 0.0;
};

// The outcome of one frame. Indices refer to the vectors given to MatchFrame.
struct FrameMatch {
  int frame = 0;
  int num_gt = 0;   // non-DCO GT objects, N_G(t)
  int num_dco = 0;  // do-not-care GT objects
  int num_det = 0;
  std::vector<MatchedPair> matches;  // TPs, sorted by GT index
  std::vector<int> missed_gt;        // FNs
  std::vector<int> false_positives;  // FPs
  std::vector<int> excused;          // unmapped detections overlapping a DCO
  std::vector<int> merged;           // detections holding >= 2 non-DCO GT centres

  int tp() const { return static_cast<int>(matches.size()); }
  int fn() const { return static_cast<int>(missed_gt.size()); }
  int fp() const { return static_cast<int>(false_positives.size()); }
  double iou_sum() const;
  // MODP(t): mean IoU of the mapped pairs; 0 without pairs.
  double modp() const;
};

// Indices of the non-DCO objects of `gt` whose box centre lies in `box`
// (Box::Contains); two or more make `box` a merged detection.
std::vector<int> GtCentresInside(const Box& box, const std::vector<GtObject>& gt);

// Matches one frame. `gt` holds every GT object of the frame, DCOs included.
// Throws aerostack::Error if the options are invalid.
FrameMatch MatchFrame(const EvaluationOptions& options, int frame, const std::vector<GtObject>& gt,
                      const std::vector<Box>& detections);

// Metric formulas on counts (see the header comment for empty denominators).
double Precision(long long tp, long long fp);
double Recall(long long tp, long long fn);
double FScore(double precision, double recall);
double NModa(long long tp, long long fp, long long fn);

struct EvaluationResult {
  long long tp = 0, fp = 0, fn = 0;
  long long dnc_excused = 0;          // unmapped detections excused by a DCO
  long long merged = 0;               // merged detections (see the header comment)
  long long frames = 0;               // evaluated frames
  long long frames_with_matches = 0;  // frames with >= 1 mapped pair
  double precision = 1.0, recall = 1.0, f_score = 0.0, n_moda = 1.0;
  double n_modp = 0.0;        // in the convention of EvaluationOptions
  double n_modp_f4de = 0.0;   // mean over frames with matches
  double n_modp_clear = 0.0;  // mean over all evaluated frames
  ModpConvention modp_convention = ModpConvention::kF4de;
};

// Sums frames (of one sequence, or of several: pooling sums counts and
// frames, so pooled N-MODP is a mean over all frames of all sequences).
class EvaluationAccumulator {
 public:
  void Add(const FrameMatch& frame);
  void Merge(const EvaluationAccumulator& other);
  EvaluationResult Result(ModpConvention convention) const;

 private:
  long long tp_ = 0, fp_ = 0, fn_ = 0, excused_ = 0, merged_ = 0, frames_ = 0;
  long long frames_with_matches_ = 0;
  double modp_sum_ = 0.0;  // sum of MODP(t) over frames with matches
};

}  // namespace aerostack
