// Tracking metrics: CLEAR MOT, the identity metrics and HOTA, over the
// evaluated frames of sequence_evaluation.h, with the IoU rule and
// do-not-care handling of the detection metrics (metrics.h).
//
// Input: ground truth with object ids and detections with track ids.
// Detections with id -1 (unconfirmed) are not part of any trajectory and are
// left out (counted in `untracked`). Per frame, a detection that the
// detection metrics excuse (unmapped, overlapping a do-not-care object,
// metrics.h) is removed first, and do-not-care objects are set aside; every
// metric below sees only the remaining gt boxes and detections. A box is a
// match candidate for a gt box when IoU >= iou_threshold (HOTA: >= alpha).
//
// CLEAR MOT (Bernardin & Stiefelhagen, EURASIP JIVP 2008, Sec. 2.1): per
// frame, the correspondences of the previous frame are kept while still
// candidates; the remaining gt boxes and detections are mapped by the
// maximum-total-IoU assignment (util/hungarian.h). A gt object mapped to a
// different track id than at its last mapping is an ID switch (mismatch;
// the last mapping at any earlier frame, as the MOTChallenge devkit counts).
//   MOTA = 1 - (FN + FP + IDSW) / GT,  MOTP = sum of matched IoU / TP
// (MOTP as mean overlap: higher is better). Fragmentations (Li, Huang &
// Nevatia, CVPR 2009): per gt object, the times its mapped state goes from
// mapped to unmapped and back later. Mostly tracked / mostly lost: mapped in
// >= 80 % / < 20 % of the frames the object is present; else partially.
//
// Identity metrics (Ristani et al., ECCV 2016 workshops, Sec. 4): gt and
// predicted trajectories are matched one-to-one so that IDTP, the number of
// frames where a matched pair's boxes are candidates, is maximal (the
// min-cost bipartite matching of IDFP + IDFN, exact by Hungarian).
//   IDP = IDTP/(IDTP+IDFP), IDR = IDTP/(IDTP+IDFN), IDF1 = 2 IDTP/(2 IDTP+IDFP+IDFN)
// with IDFN = gt boxes - IDTP, IDFP = detections - IDTP.
//
// HOTA (Luiten et al., IJCV 2021, Sec. 5 and 6): for alpha = 0.05, 0.10,
// ..., 0.95, per frame a one-to-one matching of pairs with IoU >= alpha
// that maximises first the number of matches, then the sum of A_max (the
// association score with every candidate pair counted as a match), then the
// sum of IoU (lexicographic weights, exact by Hungarian). Then
//   DetA = TP/(TP+FN+FP),  AssA = (1/TP) sum_{c in TP} A(c),
//   A(c) = TPA/(TPA+FNA+FPA) for c's gt id and track id over the sequence,
//   HOTA_alpha = sqrt(DetA AssA), LocA = mean IoU of the TPs;
// HOTA, DetA, AssA and LocA are means over the 19 alphas.
// Empty denominators give 0 (HOTA, DetA, AssA, MOTP, IDF1, IDP, IDR) and
// MOTA = 1 - (FP + IDSW) when there is no gt box.
#pragma once

#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/io/detections.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

struct TrackingResult {
  long long frames = 0;
  long long gt_boxes = 0;       // non-DCO gt boxes of the evaluated frames
  long long detections = 0;     // scored detections (tracked, not excused)
  long long untracked = 0;      // detections with id -1, left out
  long long excused = 0;        // tracked detections excused by a DCO
  long long gt_tracks = 0, predicted_tracks = 0;
  // CLEAR MOT.
  long long tp = 0, fp = 0, fn = 0, id_switches = 0, fragmentations = 0;
  double mota = 0, motp = 0;
  int mostly_tracked = 0, partially_tracked = 0, mostly_lost = 0;
  // Identity metrics.
  long long idtp = 0, idfp = 0, idfn = 0;
  double idf1 = 0, idp = 0, idr = 0;
  // HOTA, means over alpha, and per alpha (kHotaAlphas order).
  double hota = 0, deta = 0, assa = 0, loca = 0;
  std::vector<double> hota_alpha, deta_alpha, assa_alpha;
};

// The 19 localisation thresholds of HOTA: 0.05, 0.10, ..., 0.95.
std::vector<double> HotaAlphas();

// Throws aerostack::Error("path:line: ...") if a non-DCO gt box has no id
// (the simple form frame,x,y,w,h, or id < 0) or an id appears twice in one
// frame.
void CheckTrackingGroundTruth(const GroundTruth& gt, const std::string& path);

// `det_name` names the detections in messages. Throws aerostack::Error if a
// track id appears twice in one frame, or for invalid options.
TrackingResult EvaluateTracking(const EvaluationOptions& options, const GroundTruth& gt,
                                const std::vector<FrameDetections>& detections,
                                const std::string& det_name);

// "MOTA .. IDF1 .. HOTA .." table, one column per result.
std::string FormatTrackingTable(const std::vector<std::pair<std::string, TrackingResult>>& columns);

}  // namespace aerostack
