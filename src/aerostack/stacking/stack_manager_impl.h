// Internal to the stacking stage: the state behind StackManager, shared by
// the files that implement its steps (stack_manager.cc: lifecycle and stack
// pool; master_pose.cc: pose update; stack_association.cc: k-NN
// association; master_init.cc: initialisation by detections or k-means).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "aerostack/stacking/stack_manager.h"
#include "aerostack/util/statistics.h"

namespace aerostack::stacking_internal {

// Freed stacks kept for reuse, at least (StackingOptions::preallocated_stacks).
constexpr size_t kMinPooledStacks = 8;

inline bool Finite(const MotionVector& v) {
  return std::isfinite(v.position.x) && std::isfinite(v.position.y) &&
         std::isfinite(v.velocity.x) && std::isfinite(v.velocity.y) &&
         std::isfinite(v.direction_rad);
}

// Circular median: median of the differences to `reference`, wrapped.
inline double CircularMedian(const std::vector<double>& angles, double reference,
                             std::vector<double>* scratch) {
  scratch->clear();
  for (double a : angles) scratch->push_back(WrapAngle(a - reference));
  return WrapAngle(reference + Median(scratch));
}

inline cv::Point2d Rotate(cv::Point2d p, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * p.x - s * p.y, s * p.x + c * p.y};
}

}  // namespace aerostack::stacking_internal

namespace aerostack {

struct StackManager::Impl {
  struct Link {
    int master_id = -1;
    cv::Point2d offset;  // delta_j, in the vector's motion frame
    double dtheta = 0;   // theta_m - theta_j at association
  };
  struct State {
    std::unique_ptr<ImageStack> stack;
    double theta_source = 0;  // this frame's direction for use_master_direction
  };

  explicit Impl(const StackingOptions& o)
      : options(o),
        pool_cap(std::max(stacking_internal::kMinPooledStacks,
                          static_cast<size_t>(std::max(0, o.preallocated_stacks)))) {}

  std::unique_ptr<ImageStack> NewStack() const {
    return std::make_unique<ImageStack>(options.arrangement, options.AreaWidthPx(),
                                        options.AreaLengthPx(), options.height);
  }

  void Preallocate(int n) {
    while (static_cast<int>(pool.size()) < n) pool.push_back(NewStack());
  }

  // Keeps the stacks of `old` (live and pooled) for reuse, up to the cap.
  void AdoptStacks(Impl* old) {
    for (auto& st : old->states) {
      if (pool.size() < pool_cap && st.stack) pool.push_back(std::move(st.stack));
    }
    for (auto& st : old->pool) {
      if (pool.size() < pool_cap) pool.push_back(std::move(st));
    }
  }

  const StackingOptions& options;
  const size_t pool_cap;          // freed stacks kept for reuse
  std::vector<MasterInfo> infos;  // ascending id
  std::vector<State> states;      // parallel to infos
  std::unordered_map<int64_t, Link> links;
  std::unordered_map<int64_t, int> released_by;  // track -> master that released it
  std::unordered_map<int64_t, int> index_of_track;
  std::vector<std::unique_ptr<ImageStack>> pool;
  int next_id = 0;
  MedianKernel kernel = MedianKernel::kAuto;

  // Scratch kept across frames.
  std::vector<double> xs, ys, as, scratch;
  std::vector<int> share_count;
  std::vector<cv::Point2d> suggested;
  std::vector<int> related, order;
  struct Candidate {
    cv::Point2d position;
    int master_id;
  };
  std::vector<std::vector<Candidate>> candidates;  // per cluster
  std::vector<std::pair<double, int>> neighbours;

  int IndexOfMaster(int id) const {
    auto it = std::lower_bound(infos.begin(), infos.end(), id,
                               [](const MasterInfo& m, int v) { return m.id < v; });
    return it != infos.end() && it->id == id ? static_cast<int>(it - infos.begin()) : -1;
  }

  void IndexTracks(const MotionFrame& motion) {
    index_of_track.clear();
    for (size_t i = 0; i < motion.vectors.size(); ++i) {
      if (stacking_internal::Finite(motion.vectors[i]))
        index_of_track[motion.vectors[i].track_id] = static_cast<int>(i);
    }
  }

  // Median velocity of `indices` and the direction it gives (or `fallback`).
  std::pair<cv::Point2d, double> MedianVelocity(const MotionFrame& motion,
                                                const std::vector<int>& indices, double fallback);

  double SourceDirection(const MotionVector& v, double theta_source) const;

  void Unlink(int64_t track_id);

  void LinkTo(int m, const MotionVector& v);

  std::unique_ptr<ImageStack> TakeStack();

  // Starts a master at (position, angle) owning motion vectors `members`
  // (they leave their previous masters). Returns its index.
  int CreateMaster(const MotionFrame& motion, const std::vector<int>& members, cv::Point2d position,
                   double angle);

  // Whether the vectors `members` include more than init_max_master_share
  // of some master's related vectors.
  bool HoldsMostOfAMaster(const MotionFrame& motion, const std::vector<int>& members);

  void DeleteEmptyMasters();

  void DropLost();

  // Median suggested pose of the related vectors `related` (suggested, as
  // filled), and the median distances to it (MADs).
  struct Pose {
    cv::Point2d position;
    double angle = 0, position_mad = 0, angle_mad = 0;
  };
  Pose MedianPose(double reference_angle);

  // Releases the related vectors of master m whose suggestion lies beyond
  // release_distance_px of `pose`, if they are a minority and the rest
  // passes gate_min_vectors; keeps related/suggested/as parallel. Returns
  // whether any was released.
  bool ReleaseOutliers(const MotionFrame& motion, int m, const Pose& pose);

  // Median velocity and direction of the vectors `related` (related to
  // master m), and the master poses they suggest (suggested, as).
  std::pair<cv::Point2d, double> Suggest(const MotionFrame& motion, int m);

  // Returns whether the pose passed the robustness gate.
  bool UpdatePose(const MotionFrame& motion, int m);

  void Associate(const MotionFrame& motion);

  void InitializeByKMeans(const MotionFrame& motion, std::vector<int>* created);

  // Keeps the max_vectors_per_master members closest to `centre`.
  void KeepClosest(const MotionFrame& motion, cv::Point2d centre, std::vector<int>* members);
};

}  // namespace aerostack
