#include "aerostack/stacking/stacking_options.h"

#include <algorithm>
#include <cmath>

#include "aerostack/util/options.h"

namespace aerostack {

const char* ToString(StackInit i) {
  switch (i) {
    case StackInit::kDetections:
      return "detections";
    case StackInit::kKMeans:
      return "kmeans";
  }
  return "?";
}

bool FromString(std::string_view text, StackInit* i) {
  return EnumFromString(text, {StackInit::kDetections, StackInit::kKMeans}, i);
}

int StackingOptions::AreaWidthPx() const {
  const double px = area_width_m > 0 ? area_width_m / gsd_m_per_px : area_width_px;
  return std::max(1, static_cast<int>(std::lround(px)));
}

int StackingOptions::StreakRadiusPx() const {
  return streak_radius_m > 0
             ? std::max(1, static_cast<int>(std::lround(streak_radius_m / gsd_m_per_px)))
             : 0;
}

int StackingOptions::AreaLengthPx() const {
  const double px = area_length_m > 0 ? area_length_m / gsd_m_per_px : area_length_px;
  return std::max(1, static_cast<int>(std::lround(px)));
}

void StackingOptions::DescribeFields(OptionSet* set) {
  // arrangement is not a config key of its own: the pipeline sets it from
  // pipeline.stacking, the one key for the stacking mode.
  set->AddEnum("init", &init, "master initialisation: by final detections or by k-means",
               {StackInit::kDetections, StackInit::kKMeans});
  set->Add("streak_radius_m", &streak_radius_m,
           "stacked patches minus their running median along the motion over +- this many m, "
           "longer than any vehicle (0 = off, -1 = on for segmentation only)",
           Range{-1, 1000});
  set->Add("height", &height, "H: circular buffer size, layers", Range{1, 255});
  set->Add("h_min", &h_min, "H_min: a stack must exceed this height to be used, layers",
           Range{0, 1e9});
  set->Add("area_width_px", &area_width_px, "stack area width (across the motion), px",
           Range{4, 2000});
  set->Add("area_length_px", &area_length_px, "stack area length (along the motion), px",
           Range{4, 2000});
  set->Add("area_width_m", &area_width_m, "stack area width in m; > 0 overrides area_width_px",
           Range{0, 1000});
  set->Add("area_length_m", &area_length_m, "stack area length in m; > 0 overrides area_length_px",
           Range{0, 1000});
  // gsd_m_per_px is not a config key of its own: the pipeline sets it from
  // pipeline.gsd_m_per_px so the GSD is given once.
  set->Add("k", &k, "k of the k-NN association of new motion vectors", Range{1, 50});
  set->Add("knn_radius_px", &knn_radius_px, "associated vectors farther away do not vote, px",
           Range{0.5, 1000});
  set->Add("min_vectors_per_master", &min_vectors_per_master,
           "motion vectors needed to start a master", Range{1, 1000});
  set->Add("max_vectors_per_master", &max_vectors_per_master,
           "most motion vectors related to one master", Range{1, 10000});
  set->Add("init_max_master_share", &init_max_master_share,
           "a detection starts no master when it holds more than this share of one master's "
           "motion vectors (1 = off)",
           Range{0.0, 1.0});
  set->Add("max_masters", &max_masters, "most masters (and stacks) at a time", Range{1, 10000});
  set->Add("preallocated_stacks", &preallocated_stacks,
           "stacks allocated before the first frame (freed stacks are kept up to max(8, this))",
           Range{0, 10000});
  set->Add("use_master_direction", &use_master_direction,
           "pose update uses the direction of the master's median velocity for every vector "
           "(else each vector's own direction)");
  set->Add("min_speed_for_direction_px", &min_speed_for_direction_px,
           "below this median speed a master keeps its angle, px/frame", Range{0, 100});
  set->Add("gate_min_vectors", &gate_min_vectors,
           "robustness gate: fewest pose suggestions for adding a layer", Range{1, 1000});
  set->Add("gate_max_position_mad_px", &gate_max_position_mad_px,
           "robustness gate: largest median distance of suggested positions, px", Range{0, 1000});
  set->Add("gate_max_angle_mad_deg", &gate_max_angle_mad_deg,
           "robustness gate: largest median deviation of suggested angles, deg", Range{0, 180});
  set->Add("release_distance_px", &release_distance_px,
           "pose update releases a minority of related vectors whose suggestion lies farther "
           "than this from the median, px (0 = never)",
           Range{0, 1000});
  set->Add("velocity_tolerance_px", &velocity_tolerance_px,
           "suitability: largest |v_master - v_cluster|, px/frame", Range{0, 100});
  set->Add("angle_tolerance_deg", &angle_tolerance_deg,
           "suitability: largest direction difference master/cluster, deg", Range{0, 180});
  set->Add("kmeans_vehicle_length_px", &kmeans_vehicle_length_px,
           "k-means init: vehicle length, k = cluster extent / this, px", Range{1, 1000});
  set->Add("kmeans_velocity_weight", &kmeans_velocity_weight,
           "k-means init: weight of velocity against position, px per px/frame", Range{0, 1e4});
  set->Add("kmeans_iterations", &kmeans_iterations, "k-means init: most Lloyd iterations",
           Range{1, 1000});
}

void StackingOptions::Check() const {
  CheckFields(*this);
  CheckOption(gsd_m_per_px > 0 && gsd_m_per_px < 100, "pipeline", "gsd_m_per_px", gsd_m_per_px,
              "must be in (0, 100)");
  if (arrangement != StackArrangement::kAccumulation) {
    CheckOption(h_min < height, kSection, "h_min", h_min,
                "must be below stacking.height: a circular buffer never holds more layers");
  }
  CheckOption(preallocated_stacks <= max_masters, kSection, "preallocated_stacks",
              preallocated_stacks, "must be <= stacking.max_masters");
  CheckOption(max_vectors_per_master >= min_vectors_per_master, kSection, "max_vectors_per_master",
              max_vectors_per_master, "must be >= stacking.min_vectors_per_master");
  CheckOption(AreaWidthPx() >= 4 && AreaWidthPx() <= 4000, kSection,
              area_width_m > 0 ? "area_width_m" : "area_width_px",
              area_width_m > 0 ? area_width_m : area_width_px,
              "gives a stack width outside [4, 4000] px");
  CheckOption(AreaLengthPx() >= 4 && AreaLengthPx() <= 4000, kSection,
              area_length_m > 0 ? "area_length_m" : "area_length_px",
              area_length_m > 0 ? area_length_m : area_length_px,
              "gives a stack length outside [4, 4000] px");
}

}  // namespace aerostack
