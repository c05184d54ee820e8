#include "aerostack/motion/motion_options.h"

#include "aerostack/util/options.h"

namespace aerostack {

void MotionOptions::DescribeFields(OptionSet* set) {
  set->Add("min_speed_kmh", &min_speed_kmh, "slowest residual speed of a motion vector, km/h",
           Range{0.0, 1000.0});
  set->Add("max_speed_kmh", &max_speed_kmh,
           "fastest residual speed of a motion vector (faster = tracking error), km/h",
           Range{0.0, 10000.0});
  set->Add("min_track_frames", &min_track_frames, "frames a track needs to become a motion vector",
           Range{1, 1000});
  set->Add("residual_frames", &residual_frames,
           "frames over which the residual velocity is measured (< registration.history_frames)",
           Range{1, 1000});
  set->Add("max_velocity_inconsistency", &max_velocity_inconsistency,
           "largest difference of the residual velocities over the older and newer half of the "
           "baseline, as a fraction of the residual speed (0 = off)",
           Range{0.0, 100.0});
  set->Add("parallax_angle_deg", &parallax_angle_deg,
           "a residual within this angle of the ground's image motion, and at most "
           "parallax_height_m / (altitude - parallax_height_m) times as long, is static 3D "
           "structure, degrees (0 = off)",
           Range{0.0, 90.0});
  set->Add("parallax_min_vectors", &parallax_min_vectors,
           "the parallax test acts in frames where at least this many residuals pass it",
           Range{0, 1e9});
  set->Add("parallax_height_m", &parallax_height_m,
           "tallest static structure the parallax test allows for, m", Range{0.0, 10000.0});
  set->Add("parallax_focal_widths", &parallax_focal_widths,
           "assumed focal length in image widths (altitude = focal x GSD)", Range{0.05, 100.0});
  set->Add("cluster_distance_m", &cluster_distance_m, "single-linkage position threshold, m",
           Range{0.0, 1000.0});
  set->Add("cluster_length_m", &cluster_length_m,
           "single-linkage position threshold along the motion, m (>= cluster_distance_m; "
           "equal = isotropic)",
           Range{0.0, 1000.0});
  set->Add("cluster_speed_kmh", &cluster_speed_kmh,
           "single-linkage velocity-difference threshold, km/h", Range{0.0, 1000.0});
  set->Add("min_cluster_members", &min_cluster_members, "motion vectors a cluster needs",
           Range{1, 1e6});
  set->Add("dense_hint_max_vectors", &dense_hint_max_vectors,
           "vectors of linkage components of at most this size get denser corners next frame "
           "(0 = all; needs registration.dense_min_distance_px != 0)",
           Range{0, 1e6});
  set->Add("box_padding_px", &box_padding_px, "padding of the cluster box, px", Range{0.0, 1000.0});
  set->Add("roi_extend_length_m", &roi_extend_length_m,
           "motion ROI extension forward and backward along the motion, m", Range{0.0, 1000.0});
  set->Add("roi_extend_width_m", &roi_extend_width_m,
           "motion ROI extension to each side of the motion, m", Range{0.0, 1000.0});
  set->Add("direction_smoothing", &direction_smoothing,
           "weight of the cluster direction in each vector's direction (1 = cluster's)",
           Range{0.0, 1.0});
}

void MotionOptions::Check() const {
  CheckFields(*this);
  CheckOption(max_speed_kmh > min_speed_kmh, kSection, "max_speed_kmh", max_speed_kmh,
              "must exceed motion.min_speed_kmh");
  CheckOption(cluster_length_m >= cluster_distance_m, kSection, "cluster_length_m",
              cluster_length_m, "must be at least motion.cluster_distance_m");
}

}  // namespace aerostack
