// Options of image stacking (stack_manager.h): stack arrangement and size,
// master initialisation, association, pose update and suitability.
#pragma once

#include <string_view>

#include "aerostack/stacking/image_stack.h"

namespace aerostack {

class OptionSet;

enum class StackInit { kDetections, kKMeans };
const char* ToString(StackInit i);  // "detections", "kmeans"
bool FromString(std::string_view text, StackInit* i);

struct StackingOptions {
  static constexpr const char* kSection = "stacking";

  // Stack arrangement; the paper's best is the circular-buffer median. Set
  // from pipeline.stacking by the pipeline (not a config key of its own).
  StackArrangement arrangement = StackArrangement::kCircularMedian;
  // Master initialisation; the paper chose "by detections" (k-means was worse).
  StackInit init = StackInit::kDetections;
  // H: circular buffer size in layers [PAPER 50: stationary objects and most
  // relatively moving ones have disappeared by then].
  int height = 50;
  // H_min: a stack must exceed this height to replace a motion cluster [PAPER
  // 25; smaller stacks merge objects through blur].
  int h_min = 25;
  // Stack area across x along the motion, px [PAPER 100 x 300, covers trucks].
  double area_width_px = 100;
  double area_length_px = 300;
  // The same in metres; > 0 overrides the px values through gsd_m_per_px.
  double area_width_m = 0;
  double area_length_m = 0;
  // Ground sampling distance, m/px [PAPER ~0.3]; used by the metre options.
  double gsd_m_per_px = 0.3;

  // k of the k-NN association [PAPER 3].
  int k = 3;
  // Neighbours farther than this do not vote, px [GUESS: one vehicle length,
  // 5 m at 0.3 m/px].
  double knn_radius_px = 17;
  // Related motion vectors per master [PAPER 3...50].
  int min_vectors_per_master = 3;
  int max_vectors_per_master = 50;
  // A detection starts no master when it holds more than this share of one
  // master's vectors [GUESS; 1 = the paper's rule alone, "no master
  // inside"]: that master is the vehicle's, lagging behind it or beside a
  // second box on the same vehicle, and a second master would stack the
  // vehicle again and give a second box on it. A master started on two
  // vehicles (Fig. 5) has about half its vectors in each one's box.
  double init_max_master_share = 0.75;
  // Upper bound on the number of masters (memory bound) [GUESS; the paper has
  // < 50 per image].
  int max_masters = 100;
  // Stacks allocated when the manager is made, before the first frame: a new
  // 100x300x50 stack is 1.5 MB that the frame loop would otherwise zero-fill
  // and page-fault in when masters start (about 5 % of the pipeline thread on
  // simulated urban). Freed stacks are kept for reuse, up to max(8, this)
  // [GUESS: the busiest simulated scenes have ~20 masters at a time].
  int preallocated_stacks = 24;

  // Streak removal (streak_filter.h) [GUESS, not in the paper]: the pipeline
  // searches a stacked patch minus its running median along the motion over
  // +- this many metres. It must exceed the longest vehicle, or a bus is
  // flattened into two ends. 0 = off; negative = the pipeline's choice by
  // method (pipeline.h). SuitablePatches() returns the stacked image as is.
  double streak_radius_m = -1;
  int StreakRadiusPx() const;  // 0 = off

  // Pose update: related vector directions from the master's median velocity
  // (true, [PAPER hint]) or each vector's own direction_rad.
  bool use_master_direction = true;
  // Below this median speed the direction is noise and the master keeps its
  // previous angle, px/frame [GUESS].
  double min_speed_for_direction_px = 0.1;
  // Robustness gate [GUESS]: minimum suggestions, and maximum median
  // disagreement of the suggested positions (px) and angles (deg).
  int gate_min_vectors = 2;
  double gate_max_position_mad_px = 1.5;
  double gate_max_angle_mad_deg = 10;
  // Related vectors whose suggested position lies farther than this from
  // the median pose are released before the gate, px [GUESS; 0 = never]: a
  // master started on two vehicles (a merged detection, Fig. 5) holds two
  // groups that drift apart at their relative speed, and the gate would
  // otherwise skip every layer of it for as long as both stay. A minority
  // is released only when the rest still passes gate_min_vectors; it is
  // not associated to the same master again, so a detection or another
  // master can take it. 2: the best of the radii tried (docs/measurements.md).
  double release_distance_px = 2;

  // Suitability criterion 1 [GUESS]: 0.56 px/frame = 15 km/h at 0.3 m/px and
  // 25 Hz (the clustering's velocity cut, METHOD.md item 3), and 20 deg.
  double velocity_tolerance_px = 0.56;
  double angle_tolerance_deg = 20;

  // k-means initialisation [GUESS]: vehicle length along the motion (sets
  // k), px (5 m at 0.3 m/px), and the weight of velocity against position in
  // the feature vector, px per (px/frame) (d_pos / d_vel = 8 / 0.56).
  double kmeans_vehicle_length_px = 17;
  double kmeans_velocity_weight = 14;
  int kmeans_iterations = 20;

  // Stack area in px after the metre overrides (at least 1).
  int AreaWidthPx() const;
  int AreaLengthPx() const;

  void DescribeFields(OptionSet* set);
  void Check() const;
};

}  // namespace aerostack
