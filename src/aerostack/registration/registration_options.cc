#include "aerostack/registration/registration_options.h"

#include "aerostack/util/options.h"

namespace aerostack {

const char* ToString(HomographyMethod m) {
  switch (m) {
    case HomographyMethod::kRansac:
      return "ransac";
    case HomographyMethod::kMagsac:
      return "magsac";
  }
  return "ransac";
}

bool FromString(std::string_view text, HomographyMethod* m) {
  return EnumFromString(text, {HomographyMethod::kRansac, HomographyMethod::kMagsac}, m);
}

void RegistrationOptions::DescribeFields(OptionSet* set) {
  set->Add("max_features", &max_features,
           "live feature tracks per frame from the regular corner detection; new corners only "
           "fill up to this count",
           Range{10, 1e6});
  set->Add("min_distance_px", &min_distance_px,
           "minimum distance between corners and from live tracks, px", Range{1, 100});
  set->Add("harris_k", &harris_k, "Harris k in det M - k (tr M)^2", Range{0.0, 0.25});
  set->Add("quality_level", &quality_level,
           "corner response threshold relative to the frame's maximum", Range{0.0, 1.0});
  set->Add("min_roundness", &min_roundness,
           "Förstner roundness 4 det M / (tr M)^2 a corner needs (0 = off)", Range{0.0, 1.0});
  set->Add("border_px", &border_px, "no corners closer than this to the image border, px",
           Range{2, 1000});
  set->Add("dense_min_distance_px", &dense_min_distance_px,
           "minimum corner distance near the hinted moving features, px (0 = off, "
           "-1 = min_distance_px - 1, off for pipeline.method = segmentation)",
           Range{-1, 100});
  set->Add("dense_tile_px", &dense_tile_px,
           "side of the square tiles the dense corner pass runs on, px", Range{4, 256});
  set->Add("dense_max_features", &dense_max_features,
           "live tracks from the dense corner pass, on top of max_features", Range{0, 1e6});
  set->Add("dense_margin_px", &dense_margin_px,
           "padding around each hinted moving feature where dense_min_distance_px applies, px",
           Range{0, 1000});
  set->Add("subpix_half_window", &subpix_half_window, "cornerSubPix half window, px (2 -> 5x5)",
           Range{1, 20});
  set->Add("subpix_iterations", &subpix_iterations, "cornerSubPix iterations", Range{1, 1000});
  set->Add("subpix_epsilon", &subpix_epsilon, "cornerSubPix convergence, px", Range{1e-6, 1.0});
  set->Add("lk_window", &lk_window, "KLT window side, px (odd)", Range{3, 99});
  set->Add("lk_levels", &lk_levels, "KLT pyramid levels above full resolution", Range{0, 8});
  set->Add("lk_levels_predicted", &lk_levels_predicted,
           "KLT pyramid levels when starting from the predicted position (-1 = lk_levels); "
           "a frame that does not register is tracked again with lk_levels",
           Range{-1, 8});
  set->Add("lk_adapt_error_px", &lk_adapt_error_px,
           "one KLT level more in the next frame when the median error of the predicted "
           "positions of the inliers exceeds this, px (0 = never)",
           Range{0.0, 1000.0});
  set->Add("lk_iterations", &lk_iterations, "KLT iterations per level", Range{1, 1000});
  set->Add("lk_epsilon", &lk_epsilon, "KLT convergence, px", Range{1e-6, 10.0});
  set->Add("lk_min_eigen", &lk_min_eigen, "KLT minimum eigenvalue (OpenCV units)", Range{0.0, 1.0});
  set->Add("max_fb_error_px", &max_fb_error_px, "forward-backward error limit, px",
           Range{1e-3, 100.0});
  set->Add("fb_check_subsample", &fb_check_subsample,
           "backward KLT check: 1 = all tracks, k > 1 = motion candidates + every k-th track",
           Range{1, 1000});
  set->Add("fb_candidate_residual_px", &fb_candidate_residual_px,
           "residual against the chained homography that makes a track a motion candidate, px",
           Range{0.0, 1000.0});
  set->Add("predict_motion", &predict_motion,
           "start KLT at the position predicted by the previous homography");
  set->Add("history_frames", &history_frames,
           "positions kept per track (>= motion.residual_frames + 1)", Range{2, 1000});
  set->Add("plane_test_frames", &plane_test_frames,
           "tracks that moved against the chained homographies over this many frames stay "
           "out of the next fit (0 = off)",
           Range{0, 1000});
  set->Add("plane_test_px", &plane_test_px,
           "residual over plane_test_frames that keeps a track out of the fit, px",
           Range{0.0, 1000.0});
  set->Add("plane_test_fit_tracks", &plane_test_fit_tracks,
           "most tracks the ground-plane test's robust fit uses (all are tested against it)",
           Range{8, 10000000});
  set->Add("fit_max_correspondences", &fit_max_correspondences,
           "most tracks the robust homography fit samples; Gauss-Newton then refines on every "
           "inlier (0 = all)",
           Range{0, 100000000});
  set->AddEnum("method", &method, "robust homography estimator",
               {HomographyMethod::kRansac, HomographyMethod::kMagsac});
  set->Add("ransac_threshold_px", &ransac_threshold_px, "inlier threshold of the robust fit, px",
           Range{0.01, 100.0});
  set->Add("ransac_iterations", &ransac_iterations, "robust fit iterations", Range{1, 1e6});
  set->Add("ransac_confidence", &ransac_confidence, "robust fit confidence", Range{0.5, 0.999999});
  set->Add("seed", &seed, "seed of the robust fit's sampling", Range{0, 2147483647});
  set->Add("min_inliers", &min_inliers, "fewer homography inliers -> unregistered", Range{4, 1e7});
  set->Add("min_inlier_ratio", &min_inlier_ratio,
           "smaller inlier fraction of tracked features -> unregistered", Range{0.0, 1.0});
  set->Add("min_inlier_spread", &min_inlier_spread,
           "inlier bounding box below this fraction of width or height -> unregistered",
           Range{0.0, 1.0});
  set->Add("max_scale_change", &max_scale_change,
           "largest per-frame scale change |s - 1| of the homography", Range{0.0, 10.0});
  set->Add("max_anisotropy", &max_anisotropy,
           "largest per-frame anisotropy s1/s2 - 1 (shear) of the homography", Range{0.0, 10.0});
  set->Add("max_perspective", &max_perspective,
           "largest |h31| w + |h32| h of the homography (h33 = 1)", Range{0.0, 10.0});
  set->Add("affine_fallback", &affine_fallback,
           "use a robust affine fit when the homography is implausible");
  set->Add("threads", &threads, "worker threads, 0 = all cores", Range{0, 1024});
}

void RegistrationOptions::Check() const {
  CheckFields(*this);
  CheckOption(lk_window % 2 == 1, kSection, "lk_window", lk_window, "must be odd");
  CheckOption(DenseMinDistance() <= min_distance_px, kSection, "dense_min_distance_px",
              dense_min_distance_px, "must not exceed registration.min_distance_px");
  CheckOption(plane_test_frames < history_frames, kSection, "plane_test_frames",
              plane_test_frames, "must be below registration.history_frames");
  CheckOption(subpix_half_window < border_px, kSection, "subpix_half_window", subpix_half_window,
              "must be smaller than registration.border_px");
}

}  // namespace aerostack
