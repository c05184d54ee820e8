// Image stacking for moving objects (paper Sec. 4, Figs. 1 and 4-8; METHOD.md
// item 7): master vectors, their image stacks, and the replacement of motion
// clusters by suitable stacks.
//
// A master vector is a virtual motion vector that owns one image stack. Each
// frame, StackManager::Update():
//  1. drops related motion vectors that are gone (their track is no longer a
//     motion vector) and deletes masters with none left, with their stack;
//  2. updates each master's pose: every related vector j stored, when it was
//     associated at t0, its offset and angle relative to the master,
//       delta_j = R(-theta_j(t0)) (p_m(t0) - p_j(t0)),
//       dtheta_j = wrap(theta_m(t0) - theta_j(t0)),
//     and now suggests p_j(t) + R(theta_j(t)) delta_j and theta_j(t) + dtheta_j.
//     The master takes the component-wise median position and the circular
//     median angle (median of the wrapped differences to the previous angle).
//     theta_j(t) is the direction of the master's median velocity when
//     `use_master_direction` (the paper smooths single vector directions by
//     the cluster's), else each vector's own direction_rad. A robustness gate
//     [GUESS] skips the layer when fewer than gate_min_vectors suggestions
//     exist, or when their median distance to the result (MAD) exceeds
//     gate_max_position_mad_px or gate_max_angle_mad_deg, or when the frame
//     has no trustworthy camera motion. Before the gate, a minority of
//     vectors whose suggestions lie beyond release_distance_px of the median
//     is released and the pose taken again from the rest. The master
//     velocity is the component-wise median of its vectors' velocities;
//  3. associates each new motion vector by k-NN voting among the associated
//     vectors of the same motion cluster within knn_radius_px [PAPER k = 3]:
//     most votes wins, ties go to the master of the nearest tied voter; no
//     candidate leaves the vector unassociated (detections can pick it up), as
//     does a win by the master that released it. A
//     master with max_vectors_per_master takes no more vectors. Each vector
//     belongs to one master at most;
//  4. with init = kmeans: for each motion cluster none of whose members is
//     associated, k-means (x, y, w*vx, w*vy) with k = round(extent along the
//     cluster direction / vehicle length), seeded at the quantiles along the
//     direction; every group with >= min_vectors_per_master vectors starts a
//     master at its median position, angle = circular median of directions;
//  5. adds the upright stack area (width x length, centred at the master,
//     motion direction up) as a new layer of each master that passed the gate
//     (image_stack.h; 127 outside the frame).
// The pose update runs before association, so that a new vector's offsets
// are taken relative to the master's pose in the frame it joins.
//
// After detection, InitializeFromDetections() [PAPER: the chosen strategy]
// starts a master for each final detection that holds no master: at the box
// centre, velocity = median of the motion vectors inside, angle = direction of
// the motion cluster most of them belong to (circular median of their
// directions if none), taking all motion vectors inside (closest to the
// centre first, at most max_vectors_per_master; they leave their previous
// master). Existing masters are kept, never re-initialised [PAPER Fig. 5]. A
// detection with fewer than min_vectors_per_master vectors inside, or with
// more than init_max_master_share of one master's vectors [GUESS], starts
// nothing. The new stack gets its first layer in the next
// Update().
//
// Suitability [PAPER Sec. 4.5] of a master's stack for motion cluster c:
//  1. |v_m - v_c| <= velocity_tolerance_px and |wrap(theta_m - theta_c)| <=
//     angle_tolerance_deg;
//  2. the extended motion cluster (all four corners of c.roi) lies inside the
//     oriented stack area;
//  3. the master lies inside the motion cluster (c.box);
//  4. stack height > h_min;
// plus: a layer was added this frame (alignment robust, Sec. 4.1).
//
// Memory: masters are deleted with their last vector, related-vector state
// is erased with the vector, at most max_masters masters exist, and freed
// stacks are reused, so memory stays flat over arbitrarily long videos.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "aerostack/detection/search_patch.h"
#include "aerostack/geometry/homography.h"
#include "aerostack/io/detections.h"
#include "aerostack/motion/motion_types.h"
#include "aerostack/stacking/image_stack.h"
#include "aerostack/stacking/stack_view.h"
#include "aerostack/stacking/stacking_options.h"

namespace aerostack {

// What the manager exposes about a master (for drawing and tests).
struct MasterInfo {
  int id = -1;
  cv::Point2d position;            // image px
  double direction_rad = 0;        // motion direction = stack "up"
  cv::Point2d velocity;            // px/frame
  std::vector<int64_t> track_ids;  // related motion vectors, ascending
  int stack_height = 0;
  bool layer_added = false;  // a layer was added in the last Update()
  Affine2 image_from_stack = Affine2(1, 0, 0, 0, 1, 0);
};

// Why a stack is not suitable for a cluster (first failed criterion).
enum class Suitability {
  kSuitable,
  kNoLayerThisFrame,
  kVelocity,        // criterion 1, speed
  kDirection,       // criterion 1, angle
  kClusterOutside,  // criterion 2
  kMasterOutside,   // criterion 3
  kTooLow,          // criterion 4
};
const char* ToString(Suitability s);

Suitability CheckSuitability(const StackingOptions& options, const MasterInfo& master,
                             const MotionCluster& cluster);

// Thread CPU milliseconds spent in the last Update() (and in
// SuitablePatches() and InitializeFromDetections() since).
struct StackTimings {
  double drop_ms = 0;
  double pose_ms = 0;
  double association_ms = 0;
  double init_ms = 0;  // k-means in Update(), detections in InitializeFromDetections()
  double layer_ms = 0;
  double stacked_ms = 0;  // median / mean images
};

class StackManager {
 public:
  explicit StackManager(const StackingOptions& options);
  ~StackManager();
  StackManager(const StackManager&) = delete;
  StackManager& operator=(const StackManager&) = delete;

  // Per frame, before detection (steps 1-5 above). `gray` is the current
  // frame (CV_8UC1), `motion` its motion vectors and clusters.
  void Update(const cv::Mat& gray, const MotionFrame& motion);

  // Replaces *patches by the suitable stacks for cluster `c` of `motion` (the
  // frame of the last Update()), as upright SearchPatches: image = stacked
  // image, valid = StackedValid(), source "stack", stack_id = master id.
  void SuitablePatches(const MotionFrame& motion, int c, std::vector<SearchPatch>* patches);

  // After detection: initialisation by detections (see above). `motion` is
  // the frame of the last Update(). Does nothing with init = kmeans.
  void InitializeFromDetections(const std::vector<Detection>& detections,
                                const MotionFrame& motion);

  void Reset();

  const std::vector<MasterInfo>& masters() const;
  const MasterInfo* FindMaster(int id) const;
  // Stacked image of master `id` (empty Mat if unknown or empty stack).
  cv::Mat StackedImage(int id);
  // Master id of a related track, or -1.
  int MasterOfTrack(int64_t track_id) const;
  const StackTimings& timings() const { return timings_; }
  const StackingOptions& options() const { return options_; }
  // Median kernel of every stack (benchmarks; default kAuto).
  void set_median_kernel(MedianKernel kernel);
  // Bytes held by stacks (live and pooled) and per-track state.
  size_t memory_bytes() const;
  size_t tracked_links() const;

 private:
  struct Impl;
  StackingOptions options_;
  StackTimings timings_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aerostack
