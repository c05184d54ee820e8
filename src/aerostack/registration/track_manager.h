// Feature tracks and frame-to-frame registration (paper Sec. 3.2; METHOD.md
// items 2.1-2.3).
//
// Per frame t: the image pyramid (with Scharr derivatives) is built once and
// reused for forward (t-1 -> t) and backward (t -> t-1) pyramidal KLT; from
// a prediction it holds only the levels the predicted passes use (coarser
// ones are added when a pass needs them), and it is built on the calling
// thread while a worker computes the frame's corner response. The
// forward tracks that converge and stay inside the image give
// H_curr_from_prev (homography_estimator.h, robust to the few bad tracks).
// The backward check (forward-backward error at most max_fb_error_px) then
// runs on every track (fb_check_subsample = 1) or only on the tracks that
// could become motion vectors (residual against the chained homography of at
// least fb_candidate_residual_px, or not an inlier) plus every k-th other
// track (fb_check_subsample = k), which saves most of the backward pass;
// failing tracks are dropped. The every-k-th tracks do not depend on the
// fit, so their check runs beside it. New corners are then detected only where no
// live track is (corner_detector.h), up to max_features tracks; near the
// hints of SetDenseHints (moving features of the previous frame) they may be
// closer (dense_min_distance_px), up to dense_max_features more tracks.
// Tracks from that dense pass are not used for the homography, nor are the
// tracks that moved against the chained homographies over the last
// plane_test_frames (vehicles, parallax; registration_options.h); that test
// runs beside the search for new corners. Results do not depend on the
// number of threads.
//
// If a frame cannot be registered, all tracks are dropped and restarted from
// corners of that frame, so the next frame can register again; chained
// homographies never span an unregistered frame.
//
// Each track keeps its last history_frames positions; position(i, k) is the
// position k frames back and H_curr_from(k) the chained homography from frame
// t-k to t, for the multi-frame residuals of the motion stage.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "aerostack/geometry/homography.h"
#include "aerostack/registration/corner_detector.h"
#include "aerostack/registration/homography_estimator.h"
#include "aerostack/registration/registration_options.h"

namespace aerostack {

struct RegistrationTimings {
  // The new frame's pyramid: built alongside the corner response, so this
  // overlaps corners.response_ms, which is the wall time of both.
  double pyramid_ms = 0;
  double lk_forward_ms = 0;
  double lk_backward_ms = 0;  // the backward check after the fit
  // The backward check of the tracks it takes whatever the fit gives, run
  // beside the fit, in thread-ms summed over the threads that took part:
  // overlaps homography_ms, which is the wall time of both.
  double lk_backward_beside_ms = 0;
  double homography_ms = 0;
  double detect_ms = 0;  // new corners (select, subpix, dense) beside the ground-plane test
  CornerTimings corners;
  double dense_ms = 0;    // of detect_ms: the dense pass around the hints
  int dense_detected = 0; // corners it added
  double bookkeeping_ms = 0;
  double plane_test_ms = 0;  // ground-plane test, alongside the new corners' search (detect_ms)
  double total_ms = 0;
  int backward_checked = 0;  // tracks given the backward KLT check
  int full_pyramid_retries = 0;  // 1: tracked again with all lk_levels (lk_levels_predicted failed)
  int lk_levels = 0;  // pyramid levels of the (first) forward KLT pass
};

struct RegistrationResult {
  int frame_index = 0;
  // True if H_curr_from_prev is trustworthy. False for the first frame after
  // construction or Reset() (no previous frame) and for failed frames.
  bool registered = false;
  Homography H_curr_from_prev = Homography::eye();  // identity unless registered
  int tracked = 0;  // tracks that survived KLT + forward-backward check
  int inliers = 0;  // homography inliers among them
  double median_residual_px = 0;
  int detected = 0;     // new corners started this frame
  std::string failure;  // why not registered (empty for the first frame)
};

class TrackManager {
 public:
  explicit TrackManager(const RegistrationOptions& options);

  // Consumes the next frame (CV_8UC1). A frame whose size differs from the
  // previous one restarts the tracks like Reset().
  RegistrationResult Process(const cv::Mat& gray);
  // Drops all tracks and the previous frame.
  void Reset();
  // Points of the frame just processed (the motion stage's motion vectors)
  // around which the next frame detects corners at DenseMinDistance();
  // they are mapped into it by its homography. Dropped if it does not
  // register, and ignored when the dense pass is off.
  void SetDenseHints(const std::vector<cv::Point2f>& points);
  // True if the dense corner pass is on (DenseMinDistance() > 0).
  bool dense_pass() const { return options_.DenseMinDistance() > 0; }

  int size() const { return static_cast<int>(ids_.size()); }
  int64_t id(int i) const { return ids_[i]; }
  // Frames track i has been followed (0 = started in the current frame).
  int length(int i) const { return lengths_[i]; }
  // Position k frames back, 0 <= k <= min(length(i), history_frames - 1).
  cv::Point2f position(int i, int frames_back = 0) const {
    return history_[static_cast<size_t>(i) * hist_len_ + Slot(frame_count_ - 1 - frames_back)];
  }
  const std::vector<cv::Point2f>& positions() const { return curr_; }
  // True if track i was started by the dense pass around the hints.
  bool dense_born(int i) const { return dense_born_[i] != 0; }
  // True if track i failed the ground-plane test in the current frame (it
  // stays out of the next frame's homography fit).
  bool off_plane(int i) const { return off_plane_[i] != 0; }
  // Homography inlier in the current frame (false for new tracks).
  bool inlier(int i) const { return inlier_[i] != 0; }
  // Chained homography x_t = H * x_{t-k}, 0 <= k <= chain_depth().
  const Homography& H_curr_from(int frames_back) const { return chain_[frames_back]; }
  int chain_depth() const { return chain_depth_; }
  int history_frames() const { return hist_len_; }
  const RegistrationTimings& timings() const { return timings_; }

 private:
  int Slot(long long frame) const { return static_cast<int>(frame % hist_len_); }
  void DropAllTracks();
  // fresh_: new corners away from the live tracks, the regular detection's
  // first (fresh_regular_ of them), then the dense pass's.
  void FindNewCorners(const cv::Mat& gray, const RegistrationResult& result);
  // Appends a track for each point of fresh_.
  void StartTracks();
  // The homography from the good_* correspondences, without the dense-born
  // and off-plane tracks if there are any (without the dense-born ones only,
  // if the rest do not register); fills good_inlier_ for all of them.
  HomographyEstimate FitHomography();
  // Fit on the good_* tracks for which excluded(track index) is false;
  // the others are inliers if they lie within ransac_threshold_px of it.
  template <typename Excluded>
  HomographyEstimate FitWithout(Excluded excluded);
  // After the tracks and the chain moved to the current frame: off_plane_
  // from the residual over up to plane_test_frames (a robust fit over that
  // baseline for the tracks that long, the chained homographies for the
  // younger ones).
  void TestGroundPlane();
  // After a successful fit: true if the previous homography predicted the
  // good_* tracks' inliers worse than lk_adapt_error_px (median), so the
  // next frame gets a level more.
  bool PredictionMissed();
  // Up to `budget` corners at DenseMinDistance() in the tiles around the
  // dense hints, appended to fresh_.
  void DetectDense(const cv::Mat& gray, const RegistrationResult& result, int budget);
  // True if track i gets the backward check whatever the fit gives: every
  // track with fb_check_subsample <= 1, else every k-th, in turn.
  bool CheckedWhateverTheFit(int i) const;
  // Backward KLT of the n points curr[] of this frame to the previous one,
  // starting at back[] (the forward pass's start), into back[] and status[];
  // `levels` as the forward pass's. Calls on slices apart may run on two
  // threads at once.
  void BackwardKlt(const cv::Point2f* curr, cv::Point2f* back, uchar* status, int n,
                   int levels) const;
  // Tracks per slice of the backward check beside the fit: small enough
  // that the two threads end together, large enough that each KLT call's
  // set-up is a small part of it [GUESS: 256, a few slices per thread].
  static constexpr int kBackwardChunk = 256;
  // Pyramid levels of a KLT pass of this frame: lk_levels, or from a
  // prediction lk_levels_predicted plus `extra` (at most lk_levels).
  int PredictedLevels(int extra) const;
  // Builds the levels of `pyramid` above its full-resolution image up to
  // `levels` if it has fewer; returns the milliseconds that took.
  double EnsureLevels(std::vector<cv::Mat>* pyramid, int levels) const;

  RegistrationOptions options_;
  int hist_len_;  // positions kept per track
  CornerDetector corners_;
  CornerDetector dense_corners_;  // min_distance_px = DenseMinDistance()
  RegistrationOptions plane_options_;  // ransac_threshold_px = plane_test_px
  cv::Size size_;
  long long frame_count_ = 0;  // frames consumed since construction
  int frame_index_ = -1;
  bool has_prev_ = false;
  bool last_registered_ = false;
  Homography last_H_ = Homography::eye();
  int extra_levels_ = 0;  // added to lk_levels_predicted (PredictionMissed)
  std::vector<double> prediction_errors_;
  int64_t next_id_ = 0;
  // Image pyramids (with derivatives) of the previous and current frame,
  // swapped each frame. From a prediction a frame's pyramid holds
  // PredictedLevels(1) levels; coarser ones are built only when a pass needs
  // them (EnsureLevels).
  std::vector<cv::Mat> pyr_prev_, pyr_curr_;
  // Track state (structure of arrays, index = track).
  std::vector<int64_t> ids_;
  std::vector<uint8_t> dense_born_;  // 1: started by the dense pass
  std::vector<uint8_t> off_plane_;   // 1: failed the ground-plane test
  std::vector<int> lengths_;
  std::vector<cv::Point2f> history_;  // hist_len_ entries per track
  std::vector<uchar> inlier_;
  std::vector<cv::Point2f> curr_;  // current positions (== position(i, 0))
  // Per-frame scratch kept across frames.
  std::vector<cv::Point2f> prev_pts_, fwd_pts_, back_pts_, good_prev_, good_curr_;
  std::vector<uchar> fwd_status_, back_status_, good_inlier_, check_;
  std::vector<cv::Point2f> check_prev_, check_curr_;
  // The tracks checked beside the fit (CheckedWhateverTheFit), in order.
  std::vector<cv::Point2f> early_prev_, early_curr_, early_back_;
  std::vector<uchar> early_status_;
  std::vector<int> good_index_;
  std::vector<int64_t> ids_next_;
  std::vector<uint8_t> dense_born_next_;
  std::vector<cv::Point2f> fit_prev_, fit_curr_;
  std::vector<uchar> fit_inlier_;
  std::vector<int> plane_index_;
  std::vector<cv::Point2f> plane_prev_, plane_curr_;
  std::vector<int> lengths_next_;
  std::vector<cv::Point2f> history_next_;
  std::vector<cv::Point2f> fresh_;
  size_t fresh_regular_ = 0;
  std::vector<cv::Point2f> dense_hints_;
  // The dense pass's blockers (live tracks and new corners near its tiles)
  // by tile row, and those near the crop at hand.
  std::vector<std::vector<cv::Point2f>> blocker_rows_;
  std::vector<cv::Point2f> crop_blockers_;
  std::vector<uint8_t> dense_tiles_;
  std::vector<Homography> chain_;
  int chain_depth_ = 0;
  RegistrationTimings timings_;
};

// threads > 0: sets OpenCV's worker thread count (process-wide; it is only
// changed when it differs, since re-creating the TBB arena is not free).
// threads == 0: leaves OpenCV's setting alone (all cores unless changed).
void ApplyThreadSetting(int threads);

}  // namespace aerostack
