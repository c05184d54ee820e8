// Options of image registration (paper Sec. 3.2; METHOD.md item 2):
// Förstner-Harris corners with subpixel refinement, pyramidal KLT tracking
// with a forward-backward check, and a robust frame-to-frame homography
//   x_curr = H_curr_from_prev * x_prev.
//
// Defaults follow METHOD.md item 2 where it fixes them; values tagged [GUESS]
// are proposals that neither the paper nor a source pins down.
#pragma once

#include <string_view>

namespace aerostack {

class OptionSet;

// Robust estimator for the frame-to-frame homography.
enum class HomographyMethod {
  kRansac,  // cv::RANSAC (Fischler & Bolles, the paper's ref 47)
  kMagsac,  // cv::USAC_MAGSAC (OpenCV's USAC framework)
};
const char* ToString(HomographyMethod m);
bool FromString(std::string_view text, HomographyMethod* m);

struct RegistrationOptions {
  static constexpr const char* kSection = "registration";

  // --- Corners (METHOD.md 2.1) ---
  // Number of live feature tracks kept per frame; new corners are detected
  // only to fill up to this count (the dense pass below has its own). The paper tracks ~20,000 at full
  // resolution. 6,000 is a [GUESS] trade-off: KLT time grows linearly with
  // the count (bench/motion_bench.cc prints the per-step times). With the
  // candidate backward check the stage measured 24.5 ms per 1920x1080 frame
  // on two cores (37 ms on one) when both cores were free; halving the count
  // drops the parked recall from 0.89 to 0.51 (simulator, 150 frames, both
  // with lk_levels = 2).
  int max_features = 6000;
  // Minimum distance between corners and between a new corner and a live
  // track, px (METHOD.md: 4). Also the cell size of the detection grid.
  int min_distance_px = 4;
  // Harris k in R = det M - k (tr M)^2 (METHOD.md: 0.04).
  double harris_k = 0.04;
  // Corners need R >= quality_level * max R of the frame (METHOD.md: 0.001,
  // low on purpose so that many features are found). R grows with the 4th
  // power of contrast, so against white lane markings 0.001 leaves a dark
  // car on dark asphalt (contrast ~15 grey levels) without corners. 0.0003
  // [GUESS]: finds such cars; 0.0001 finds a few more for 1.6 times the
  // tracks (docs/measurements.md).
  double quality_level = 0.0003;
  // Förstner roundness q = 4 det M / (tr M)^2 in [0, 1]; corners with a
  // smaller q are dropped (ip_fop default 0.3; 0 disables the filter).
  double min_roundness = 0.3;
  // Corners closer than this to the image border are not detected, px
  // [GUESS, measured; the least cornerSubPix's window allows]. Vehicles
  // driving along the frame edge have their corners there; with a wider
  // border they get too few vectors (docs/measurements.md).
  int border_px = 3;
  // Denser corners near moving features: around the points given by
  // TrackManager::SetDenseHints (the motion stage passes its motion
  // vectors), mapped into the next frame and padded by dense_margin_px, new
  // corners need only dense_min_distance_px to each other and to live tracks
  // (0 = off, -1 = min_distance_px - 1; the pipeline turns it off for the
  // segmentation method). A slow car next to parked ones keeps tracks of the
  // ground and of its neighbours that its edges drag along; with
  // min_distance_px they keep new corners off the car. Tracks started this
  // way stay out of the homography fit: near a moving object they are
  // dragged by fractions of a pixel. [GUESS; docs/measurements.md]
  int dense_min_distance_px = -1;
  // The pass runs on the square tiles of this side that come within
  // dense_margin_px of a mapped hint [GUESS: 8 and 4; larger tiles cost
  // more tracks for no recall].
  int dense_tile_px = 8;
  // Tracks from the dense pass are counted apart: max_features regular
  // tracks plus up to this many dense-born ones, so that the pass still runs
  // when the regular tracks fill max_features (1920x1080) [GUESS].
  int dense_max_features = 2000;
  int dense_margin_px = 4;
  // dense_min_distance_px with -1 resolved.
  int DenseMinDistance() const {
    return dense_min_distance_px < 0 ? min_distance_px - 1 : dense_min_distance_px;
  }
  // cornerSubPix half window (2 -> 5x5), iterations and epsilon (METHOD.md).
  int subpix_half_window = 2;
  int subpix_iterations = 20;
  double subpix_epsilon = 0.01;

  // --- KLT (METHOD.md 2.2) ---
  // LK window side, px (METHOD.md: 11; objects are small, 21 would straddle
  // object and background).
  int lk_window = 11;
  // Pyramid levels above the full-resolution image (METHOD.md: 3).
  int lk_levels = 3;
  // Levels used when KLT starts from the position the previous homography
  // predicts (predict_motion): what is left to find is the object's own
  // motion (<= ~3 px/frame at 0.3 m/px, 25 Hz) plus jitter, which the full-
  // resolution 11 px window covers. If that frame does not register, KLT
  // runs again with lk_levels. [GUESS, measured in bench/motion_accuracy_bench:
  // 0 registers the simulated presets as accurately as 1 and 3, with the
  // same cluster recall, and a level costs as much KLT time as the full
  // resolution]; -1 = always lk_levels.
  int lk_levels_predicted = 0;
  // Adaptive depth: when the median distance, over the inliers, between a
  // track's predicted and tracked position exceeds this (the camera motion
  // changed by more than the prediction covers), the next frame tracks with
  // one level more than lk_levels_predicted; 0 = never [GUESS: 1 px, a fifth
  // of the 11 px window's half-width].
  double lk_adapt_error_px = 1.0;
  int lk_iterations = 20;
  double lk_epsilon = 0.03;
  // Minimum eigenvalue of the LK normal matrix (OpenCV default 1e-4).
  double lk_min_eigen = 1e-4;
  // Forward-backward error limit, px (METHOD.md: 0.5).
  double max_fb_error_px = 0.5;
  // Which tracks get the backward KLT check. 1: all (METHOD.md). k > 1: the
  // tracks that could become motion vectors (not a homography inlier, or a
  // residual against the chained homography of at least
  // fb_candidate_residual_px over 1, 5 or all kept frames) plus every k-th
  // other track, so that bad static tracks are still weeded out over k
  // frames; the homography is then fitted on the forward tracks (RANSAC
  // removes the outliers). The backward pass costs as much as the forward
  // one, so 4 saves most of it [GUESS].
  int fb_check_subsample = 4;
  // 0.5 px is half of the smallest residual of a 5 km/h (0.2 px/frame)
  // vehicle over the motion stage's 5-frame minimum track [GUESS].
  double fb_candidate_residual_px = 0.5;
  // Predict each track's position with the previous frame's homography
  // (constant camera motion) as the LK start [GUESS: helps low frame rates].
  bool predict_motion = true;
  // Positions kept per track (>= the motion stage's residual frames + 1).
  int history_frames = 16;

  // --- Homography (METHOD.md 2.3) ---
  // Ground-plane test over several frames [GUESS, not in the paper]: a track
  // whose position plane_test_frames back (or as far back as it and the
  // chained homographies reach), mapped through them, misses its current
  // position by more than plane_test_px is left out of the next frame's
  // homography fit (0 frames = off). One frame step cannot tell slow vehicles
  // from the ground: at the working scale (0.25 m/px) and 30 Hz a car at
  // 25 km/h moves less than the 1 px RANSAC threshold per frame, so the
  // crowd at an intersection pulls the fit (UAVDT M0703: 0.6 px per frame at
  // the image centre against its background-only homographies). Over 10
  // frames a car at 5 km/h moves 1.9 px there, while ground points stay
  // within KLT noise; elevated structure whose parallax accumulates leaves
  // the fit too. If the remaining tracks do not register, the fit uses all.
  int plane_test_frames = 10;
  double plane_test_px = 1.0;
  // The test's robust fit uses at most this many of the tracks (evenly
  // spaced in track order), and every track is then tested against it: a
  // homography has 8 degrees of freedom, and 1000 spread tracks pin it far
  // below the KLT noise, for a third of the cost at 1920x1080 [GUESS].
  int plane_test_fit_tracks = 1000;
  // With more correspondences than this, the robust fit runs on this many
  // (evenly spaced in track order) and Gauss-Newton then refines the
  // homography on every inlier: OpenCV's refinement over 6,000 tracks took
  // most of the step's 2 ms per 1920x1080 frame, and 1,500 spread tracks
  // find the inliers as surely as all [GUESS, docs/measurements.md motion
  // speed]. 0 = fit on all.
  int fit_max_correspondences = 1500;
  HomographyMethod method = HomographyMethod::kRansac;
  // Inlier threshold of the robust fit, px (METHOD.md: 1.0).
  double ransac_threshold_px = 1.0;
  int ransac_iterations = 2000;
  double ransac_confidence = 0.995;
  // Seed of the robust estimator's random sampling (determinism).
  int seed = 1;
  // Failure criteria: a frame is unregistered if fewer inliers than this...
  int min_inliers = 30;
  // ...or a smaller inlier fraction of the tracked features [GUESS]...
  double min_inlier_ratio = 0.2;
  // ...or the inliers' bounding box spans less than this fraction of the
  // image width or height (degenerate configuration) [GUESS]...
  double min_inlier_spread = 0.15;
  // ...or the transform is implausible for one frame step [GUESS]: the
  // singular values s1 >= s2 of the linear part must lie in
  // [1 - max_scale_change, 1 + max_scale_change], s1/s2 - 1 (anisotropy,
  // i.e. shear) must not exceed max_anisotropy, and the perspective terms
  // must change the homogeneous scale by at most max_perspective across the
  // image (|h31| w + |h32| h, with h33 = 1). EgTest01 (oblique in places)
  // reaches 0.08 between frames, so the perspective bound is 0.2.
  double max_scale_change = 0.25;
  double max_anisotropy = 0.1;
  double max_perspective = 0.2;  // EgTest01 (oblique) reaches ~0.08 per frame
  // If the homography is implausible, try an affine fit (zero perspective)
  // and use it when it passes the same checks [GUESS: a rare ill-conditioned
  // perspective fit on EgTest01 otherwise breaks the tracks].
  bool affine_fallback = true;

  // Worker threads for this stage: 0 = OpenCV's setting (all cores), n > 0 =
  // n threads while the stage runs.
  int threads = 0;

  void DescribeFields(OptionSet* set);
  void Check() const;
};

}  // namespace aerostack
