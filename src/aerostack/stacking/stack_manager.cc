#include "aerostack/stacking/stack_manager.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"
#include "aerostack/util/timer.h"

namespace aerostack {

// ---------------------------------------------------------------- options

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
  if (text == "detections")
    *i = StackInit::kDetections;
  else if (text == "kmeans")
    *i = StackInit::kKMeans;
  else
    return false;
  return true;
}

const char* ToString(Suitability s) {
  switch (s) {
    case Suitability::kSuitable:
      return "suitable";
    case Suitability::kNoLayerThisFrame:
      return "no layer this frame";
    case Suitability::kVelocity:
      return "speed differs";
    case Suitability::kDirection:
      return "direction differs";
    case Suitability::kClusterOutside:
      return "extended cluster not inside the stack area";
    case Suitability::kMasterOutside:
      return "master not inside the cluster";
    case Suitability::kTooLow:
      return "stack height <= h_min";
  }
  return "?";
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
  set->AddEnum("arrangement", &arrangement,
               "stack arrangement: accumulation image, circular-buffer mean or median",
               {StackArrangement::kAccumulation, StackArrangement::kCircularMean,
                StackArrangement::kCircularMedian});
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

// ----------------------------------------------------------- suitability

Suitability CheckSuitability(const StackingOptions& options, const MasterInfo& master,
                             const MotionCluster& cluster) {
  if (!master.layer_added) return Suitability::kNoLayerThisFrame;
  // Written as !(x <= tolerance) so that NaN fails.
  if (!(cv::norm(master.velocity - cluster.velocity) <= options.velocity_tolerance_px)) {
    return Suitability::kVelocity;
  }
  if (!(std::abs(WrapAngle(master.direction_rad - cluster.direction_rad)) <=
        options.angle_tolerance_deg * M_PI / 180.0)) {
    return Suitability::kDirection;
  }
  OrientedBox area;
  area.center = master.position;
  area.angle_rad = master.direction_rad;
  area.length = options.AreaLengthPx();
  area.width = options.AreaWidthPx();
  for (const cv::Point2d& corner : cluster.roi.Corners()) {
    if (!area.Contains(corner, 1e-6)) return Suitability::kClusterOutside;
  }
  if (!cluster.box.Contains(master.position)) return Suitability::kMasterOutside;
  if (master.stack_height <= options.h_min) return Suitability::kTooLow;
  return Suitability::kSuitable;
}

// --------------------------------------------------------------- manager

namespace {

// Freed stacks kept for reuse, at least (StackingOptions::preallocated_stacks).
constexpr size_t kMinPooledStacks = 8;

bool Finite(const MotionVector& v) {
  return std::isfinite(v.position.x) && std::isfinite(v.position.y) &&
         std::isfinite(v.velocity.x) && std::isfinite(v.velocity.y) &&
         std::isfinite(v.direction_rad);
}

// Median of `values` (mean of the two middle ones for an even count);
// reorders them. Requires a non-empty input.
double Median(std::vector<double>* values) {
  auto& v = *values;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + mid);
  return 0.5 * (lower + upper);
}

// Circular median: median of the differences to `reference`, wrapped.
double CircularMedian(const std::vector<double>& angles, double reference,
                      std::vector<double>* scratch) {
  scratch->clear();
  for (double a : angles) scratch->push_back(WrapAngle(a - reference));
  return WrapAngle(reference + Median(scratch));
}

cv::Point2d Rotate(cv::Point2d p, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * p.x - s * p.y, s * p.x + c * p.y};
}

}  // namespace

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
        pool_cap(
            std::max(kMinPooledStacks, static_cast<size_t>(std::max(0, o.preallocated_stacks)))) {}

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
      if (Finite(motion.vectors[i]))
        index_of_track[motion.vectors[i].track_id] = static_cast<int>(i);
    }
  }

  // Median velocity of `indices` and the direction it gives (or `fallback`).
  std::pair<cv::Point2d, double> MedianVelocity(const MotionFrame& motion,
                                                const std::vector<int>& indices, double fallback) {
    xs.clear();
    ys.clear();
    for (int i : indices) {
      xs.push_back(motion.vectors[i].velocity.x);
      ys.push_back(motion.vectors[i].velocity.y);
    }
    const cv::Point2d v(Median(&xs), Median(&ys));
    const double direction =
        cv::norm(v) >= options.min_speed_for_direction_px ? std::atan2(v.y, v.x) : fallback;
    return {v, direction};
  }

  double SourceDirection(const MotionVector& v, double theta_source) const {
    return options.use_master_direction ? theta_source : v.direction_rad;
  }

  void Unlink(int64_t track_id) {
    auto it = links.find(track_id);
    if (it == links.end()) return;
    const int m = IndexOfMaster(it->second.master_id);
    if (m >= 0) {
      auto& ids = infos[m].track_ids;
      ids.erase(std::remove(ids.begin(), ids.end(), track_id), ids.end());
    }
    links.erase(it);
  }

  void LinkTo(int m, const MotionVector& v) {
    const MasterInfo& info = infos[m];
    const double theta = SourceDirection(v, states[m].theta_source);
    Link link;
    link.master_id = info.id;
    link.offset = Rotate(info.position - v.position, -theta);
    link.dtheta = WrapAngle(info.direction_rad - theta);
    links[v.track_id] = link;
    auto& ids = infos[m].track_ids;
    ids.insert(std::upper_bound(ids.begin(), ids.end(), v.track_id), v.track_id);
  }

  std::unique_ptr<ImageStack> TakeStack() {
    if (!pool.empty()) {
      auto stack = std::move(pool.back());
      pool.pop_back();
      stack->Clear();
      stack->set_median_kernel(kernel);
      return stack;
    }
    auto stack = NewStack();
    stack->set_median_kernel(kernel);
    return stack;
  }

  // Starts a master at (position, angle) owning motion vectors `members`
  // (they leave their previous masters). Returns its index.
  int CreateMaster(const MotionFrame& motion, const std::vector<int>& members, cv::Point2d position,
                   double angle) {
    MasterInfo info;
    info.id = next_id++;
    info.position = position;
    info.direction_rad = WrapAngle(angle);
    info.image_from_stack = ImageFromUprightPatch(position, info.direction_rad,
                                                  options.AreaWidthPx(), options.AreaLengthPx());
    State state;
    state.stack = TakeStack();
    const auto [velocity, theta_source] = MedianVelocity(motion, members, info.direction_rad);
    info.velocity = velocity;
    state.theta_source = theta_source;
    for (int i : members) Unlink(motion.vectors[i].track_id);
    infos.push_back(std::move(info));
    states.push_back(std::move(state));
    const int m = static_cast<int>(infos.size()) - 1;
    for (int i : members) LinkTo(m, motion.vectors[i]);
    return m;
  }

  // Whether the vectors `members` include more than init_max_master_share
  // of some master's related vectors.
  bool HoldsMostOfAMaster(const MotionFrame& motion, const std::vector<int>& members) {
    share_count.assign(infos.size(), 0);
    for (int i : members) {
      auto it = links.find(motion.vectors[i].track_id);
      if (it == links.end()) continue;
      const int m = IndexOfMaster(it->second.master_id);
      if (m >= 0) ++share_count[m];
    }
    for (size_t m = 0; m < infos.size(); ++m) {
      if (share_count[m] >
          options.init_max_master_share * static_cast<double>(infos[m].track_ids.size()))
        return true;
    }
    return false;
  }

  void DeleteEmptyMasters() {
    for (size_t m = 0; m < infos.size();) {
      if (!infos[m].track_ids.empty()) {
        ++m;
        continue;
      }
      if (pool.size() < pool_cap) pool.push_back(std::move(states[m].stack));
      infos.erase(infos.begin() + static_cast<long>(m));
      states.erase(states.begin() + static_cast<long>(m));
    }
  }

  void DropLost() {
    for (auto it = links.begin(); it != links.end();) {
      if (index_of_track.count(it->first) == 0) {
        it = links.erase(it);
      } else {
        ++it;
      }
    }
    for (auto it = released_by.begin(); it != released_by.end();) {
      if (index_of_track.count(it->first) == 0 || links.count(it->first) != 0 ||
          IndexOfMaster(it->second) < 0) {
        it = released_by.erase(it);
      } else {
        ++it;
      }
    }
    for (MasterInfo& info : infos) {
      auto& ids = info.track_ids;
      ids.erase(
          std::remove_if(ids.begin(), ids.end(), [this](int64_t t) { return links.count(t) == 0; }),
          ids.end());
    }
    DeleteEmptyMasters();
  }

  // Median suggested pose of the related vectors `related` (suggested, as
  // filled), and the median distances to it (MADs).
  struct Pose {
    cv::Point2d position;
    double angle = 0, position_mad = 0, angle_mad = 0;
  };
  Pose MedianPose(double reference_angle) {
    Pose pose;
    pose.angle = CircularMedian(as, reference_angle, &scratch);
    xs.clear();
    ys.clear();
    for (const cv::Point2d& p : suggested) {
      xs.push_back(p.x);
      ys.push_back(p.y);
    }
    pose.position = cv::Point2d(Median(&xs), Median(&ys));
    xs.clear();
    ys.clear();
    for (size_t j = 0; j < suggested.size(); ++j) {
      xs.push_back(cv::norm(suggested[j] - pose.position));
      ys.push_back(std::abs(WrapAngle(as[j] - pose.angle)));
    }
    pose.position_mad = Median(&xs);
    pose.angle_mad = Median(&ys);
    return pose;
  }

  // Releases the related vectors of master m whose suggestion lies beyond
  // release_distance_px of `pose`, if they are a minority and the rest
  // passes gate_min_vectors; keeps related/suggested/as parallel. Returns
  // whether any was released.
  bool ReleaseOutliers(const MotionFrame& motion, int m, const Pose& pose) {
    const double limit = options.release_distance_px;
    if (!(limit > 0)) return false;
    size_t far = 0;
    for (const cv::Point2d& p : suggested) far += cv::norm(p - pose.position) > limit;
    const size_t kept = suggested.size() - far;
    if (far == 0 || far >= kept || static_cast<int>(kept) < options.gate_min_vectors) return false;
    size_t out = 0;
    for (size_t j = 0; j < suggested.size(); ++j) {
      if (cv::norm(suggested[j] - pose.position) > limit) {
        const int64_t track = motion.vectors[related[j]].track_id;
        Unlink(track);
        released_by[track] = infos[m].id;
        continue;
      }
      related[out] = related[j];
      suggested[out] = suggested[j];
      as[out] = as[j];
      ++out;
    }
    related.resize(out);
    suggested.resize(out);
    as.resize(out);
    return true;
  }

  // Median velocity and direction of the vectors `related` (related to
  // master m), and the master poses they suggest (suggested, as).
  std::pair<cv::Point2d, double> Suggest(const MotionFrame& motion, int m) {
    const auto velocity_direction = MedianVelocity(motion, related, infos[m].direction_rad);
    suggested.clear();
    as.clear();
    for (int i : related) {
      const MotionVector& v = motion.vectors[i];
      const Link& link = links.at(v.track_id);
      const double theta = SourceDirection(v, velocity_direction.second);
      suggested.push_back(v.position + Rotate(link.offset, theta));
      as.push_back(theta + link.dtheta);
    }
    return velocity_direction;
  }

  // Returns whether the pose passed the robustness gate.
  bool UpdatePose(const MotionFrame& motion, int m) {
    MasterInfo& info = infos[m];
    related.clear();
    for (int64_t t : info.track_ids) related.push_back(index_of_track.at(t));
    auto [velocity, theta_source] = Suggest(motion, m);
    Pose pose = MedianPose(info.direction_rad);
    if (ReleaseOutliers(motion, m, pose)) {
      // Velocity, direction and pose of the rest alone.
      std::tie(velocity, theta_source) = Suggest(motion, m);
      pose = MedianPose(info.direction_rad);
    }
    info.velocity = velocity;
    states[m].theta_source = theta_source;
    info.position = pose.position;
    info.direction_rad = pose.angle;
    info.image_from_stack = ImageFromUprightPatch(pose.position, pose.angle, options.AreaWidthPx(),
                                                  options.AreaLengthPx());
    return static_cast<int>(related.size()) >= options.gate_min_vectors &&
           pose.position_mad <= options.gate_max_position_mad_px &&
           pose.angle_mad <= options.gate_max_angle_mad_deg * M_PI / 180.0;
  }

  void Associate(const MotionFrame& motion) {
    const size_t nc = motion.clusters.size();
    if (candidates.size() < nc) candidates.resize(nc);
    for (size_t c = 0; c < nc; ++c) candidates[c].clear();
    for (const MotionVector& v : motion.vectors) {
      if (v.cluster < 0 || static_cast<size_t>(v.cluster) >= nc || !Finite(v)) continue;
      auto it = links.find(v.track_id);
      if (it != links.end()) candidates[v.cluster].push_back({v.position, it->second.master_id});
    }
    const double r2 = options.knn_radius_px * options.knn_radius_px;
    for (const MotionVector& v : motion.vectors) {
      if (v.cluster < 0 || static_cast<size_t>(v.cluster) >= nc || !Finite(v)) continue;
      if (links.count(v.track_id) != 0) continue;
      neighbours.clear();
      for (const Candidate& cand : candidates[v.cluster]) {
        const cv::Point2d d = cand.position - v.position;
        const double d2 = d.dot(d);
        if (d2 <= r2) neighbours.push_back({d2, cand.master_id});
      }
      if (neighbours.empty()) continue;
      const size_t k = std::min(neighbours.size(), static_cast<size_t>(options.k));
      std::partial_sort(neighbours.begin(), neighbours.begin() + static_cast<long>(k),
                        neighbours.end());
      // Most votes; ties: the tied master whose voter is nearest, i.e. the
      // first tied one in distance order.
      int best = -1, best_votes = 0;
      for (size_t a = 0; a < k; ++a) {
        int votes = 0;
        for (size_t b = 0; b < k; ++b) votes += neighbours[b].second == neighbours[a].second;
        if (votes > best_votes) {
          best_votes = votes;
          best = neighbours[a].second;
        }
      }
      const int m = IndexOfMaster(best);
      if (m < 0 || static_cast<int>(infos[m].track_ids.size()) >= options.max_vectors_per_master) {
        continue;
      }
      const auto released = released_by.find(v.track_id);
      if (released != released_by.end() && released->second == best) continue;
      LinkTo(m, v);
    }
  }

  void InitializeByKMeans(const MotionFrame& motion, std::vector<int>* created) {
    const int min_n = options.min_vectors_per_master;
    std::vector<int> members;
    for (size_t c = 0; c < motion.clusters.size(); ++c) {
      if (static_cast<int>(infos.size()) >= options.max_masters) return;
      const MotionCluster& cluster = motion.clusters[c];
      members.clear();
      bool has_master = false;
      for (int i : cluster.members) {
        if (i < 0 || static_cast<size_t>(i) >= motion.vectors.size()) continue;
        const MotionVector& v = motion.vectors[i];
        if (!Finite(v)) continue;
        if (links.count(v.track_id) != 0) has_master = true;
        members.push_back(i);
      }
      if (has_master || static_cast<int>(members.size()) < min_n) continue;
      const cv::Point2d axis(std::cos(cluster.direction_rad), std::sin(cluster.direction_rad));
      auto along = [&](int i) { return motion.vectors[i].position.dot(axis); };
      std::sort(members.begin(), members.end(), [&](int a, int b) {
        const double pa = along(a), pb = along(b);
        return pa != pb ? pa < pb : motion.vectors[a].track_id < motion.vectors[b].track_id;
      });
      const double extent = along(members.back()) - along(members.front());
      int k = std::max(1, static_cast<int>(std::lround(extent / options.kmeans_vehicle_length_px)));
      k = std::min(k, std::max(1, static_cast<int>(members.size()) / min_n));
      const int n = static_cast<int>(members.size());
      const double w = options.kmeans_velocity_weight;
      auto feature = [&](int i) {
        const MotionVector& v = motion.vectors[i];
        return cv::Vec4d(v.position.x, v.position.y, w * v.velocity.x, w * v.velocity.y);
      };
      std::vector<cv::Vec4d> centres(static_cast<size_t>(k));
      for (int g = 0; g < k; ++g) {
        const int q = std::min(n - 1, static_cast<int>((g + 0.5) * n / k));
        centres[g] = feature(members[q]);
      }
      std::vector<int> label(static_cast<size_t>(n), 0);
      for (int iter = 0; iter < options.kmeans_iterations; ++iter) {
        bool changed = iter == 0;
        for (int j = 0; j < n; ++j) {
          const cv::Vec4d f = feature(members[j]);
          int best = 0;
          double best_d = std::numeric_limits<double>::infinity();
          for (int g = 0; g < k; ++g) {
            const double d = cv::norm(f - centres[g], cv::NORM_L2SQR);
            if (d < best_d) {
              best_d = d;
              best = g;
            }
          }
          if (label[j] != best) changed = true;
          label[j] = best;
        }
        if (!changed) break;
        std::vector<cv::Vec4d> sums(static_cast<size_t>(k), cv::Vec4d(0, 0, 0, 0));
        std::vector<int> counts(static_cast<size_t>(k), 0);
        for (int j = 0; j < n; ++j) {
          sums[label[j]] += feature(members[j]);
          ++counts[label[j]];
        }
        for (int g = 0; g < k; ++g) {
          if (counts[g] > 0) centres[g] = sums[g] * (1.0 / counts[g]);
        }
      }
      for (int g = 0; g < k; ++g) {
        if (static_cast<int>(infos.size()) >= options.max_masters) return;
        std::vector<int> group;
        for (int j = 0; j < n; ++j) {
          if (label[j] == g) group.push_back(members[j]);
        }
        if (static_cast<int>(group.size()) < min_n) continue;
        xs.clear();
        ys.clear();
        as.clear();
        for (int i : group) {
          xs.push_back(motion.vectors[i].position.x);
          ys.push_back(motion.vectors[i].position.y);
          as.push_back(motion.vectors[i].direction_rad);
        }
        const cv::Point2d centre(Median(&xs), Median(&ys));
        const double angle = CircularMedian(as, cluster.direction_rad, &scratch);
        KeepClosest(motion, centre, &group);
        created->push_back(CreateMaster(motion, group, centre, angle));
      }
    }
  }

  // Keeps the max_vectors_per_master members closest to `centre`.
  void KeepClosest(const MotionFrame& motion, cv::Point2d centre, std::vector<int>* members) {
    auto dist = [&](int i) { return cv::norm(motion.vectors[i].position - centre); };
    std::stable_sort(members->begin(), members->end(),
                     [&](int a, int b) { return dist(a) < dist(b); });
    if (static_cast<int>(members->size()) > options.max_vectors_per_master) {
      members->resize(static_cast<size_t>(options.max_vectors_per_master));
    }
  }
};

StackManager::StackManager(const StackingOptions& options)
    : options_(options), impl_(std::make_unique<Impl>(options_)) {
  options_.Check();
  impl_->Preallocate(options_.preallocated_stacks);
}

StackManager::~StackManager() = default;

void StackManager::Reset() {
  const MedianKernel kernel = impl_->kernel;
  auto fresh = std::make_unique<Impl>(options_);
  fresh->kernel = kernel;
  fresh->AdoptStacks(impl_.get());  // no allocation in the frame loop after a restart
  impl_ = std::move(fresh);
  timings_ = {};
}

void StackManager::Update(const cv::Mat& gray, const MotionFrame& motion) {
  AEROSTACK_CHECK(gray.type() == CV_8UC1 && !gray.empty());
  Impl& s = *impl_;
  timings_ = {};
  CpuStopwatch watch;
  s.IndexTracks(motion);
  s.DropLost();
  timings_.drop_ms = watch.ElapsedMs();

  watch.Restart();
  std::vector<char> robust(s.infos.size(), 0);
  for (size_t m = 0; m < s.infos.size(); ++m) {
    robust[m] = s.UpdatePose(motion, static_cast<int>(m)) && motion.registered;
  }
  timings_.pose_ms = watch.ElapsedMs();

  watch.Restart();
  s.Associate(motion);
  timings_.association_ms = watch.ElapsedMs();

  watch.Restart();
  if (options_.init == StackInit::kKMeans) {
    std::vector<int> created;
    s.InitializeByKMeans(motion, &created);
    robust.resize(s.infos.size(), motion.registered ? 1 : 0);
  }
  timings_.init_ms = watch.ElapsedMs();

  watch.Restart();
  for (size_t m = 0; m < s.infos.size(); ++m) {
    MasterInfo& info = s.infos[m];
    info.layer_added = robust[m] != 0;
    if (info.layer_added) s.states[m].stack->AddLayer(gray, info.image_from_stack);
    info.stack_height = s.states[m].stack->height();
  }
  timings_.layer_ms = watch.ElapsedMs();
}

void StackManager::SuitablePatches(const MotionFrame& motion, int c,
                                   std::vector<SearchPatch>* patches) {
  AEROSTACK_CHECK(patches != nullptr);
  patches->clear();
  if (c < 0 || static_cast<size_t>(c) >= motion.clusters.size()) return;
  CpuStopwatch watch;
  Impl& s = *impl_;
  for (size_t m = 0; m < s.infos.size(); ++m) {
    const MasterInfo& info = s.infos[m];
    if (CheckSuitability(options_, info, motion.clusters[c]) != Suitability::kSuitable) continue;
    SearchPatch patch;
    patch.image = s.states[m].stack->Stacked();
    patch.valid = s.states[m].stack->StackedValid();
    patch.image_from_patch = info.image_from_stack;
    patch.source = "stack";
    patch.stack_id = info.id;
    patch.master_position = info.position;
    patch.cluster = c;
    patches->push_back(std::move(patch));
  }
  timings_.stacked_ms += watch.ElapsedMs();
}

void StackManager::InitializeFromDetections(const std::vector<Detection>& detections,
                                            const MotionFrame& motion) {
  if (options_.init != StackInit::kDetections) return;
  CpuStopwatch watch;
  Impl& s = *impl_;
  s.IndexTracks(motion);
  std::vector<int> inside;
  std::vector<int> cluster_votes;
  for (const Detection& det : detections) {
    if (static_cast<int>(s.infos.size()) >= options_.max_masters) break;
    if (!(det.box.area() > 0) || !std::isfinite(det.box.x) || !std::isfinite(det.box.y)) continue;
    bool has_master = false;
    for (const MasterInfo& info : s.infos) has_master |= det.box.Contains(info.position);
    if (has_master) continue;
    inside.clear();
    for (size_t i = 0; i < motion.vectors.size(); ++i) {
      const MotionVector& v = motion.vectors[i];
      if (Finite(v) && det.box.Contains(v.position)) inside.push_back(static_cast<int>(i));
    }
    if (static_cast<int>(inside.size()) < options_.min_vectors_per_master) continue;
    if (options_.init_max_master_share < 1 && s.HoldsMostOfAMaster(motion, inside)) continue;
    const cv::Point2d centre = det.box.center();
    s.KeepClosest(motion, centre, &inside);
    // Angle: the motion cluster most of the vectors belong to (lowest index
    // on ties), else the circular median of their directions.
    cluster_votes.assign(motion.clusters.size(), 0);
    int best_cluster = -1;
    for (int i : inside) {
      const int c = motion.vectors[i].cluster;
      if (c < 0 || static_cast<size_t>(c) >= motion.clusters.size()) continue;
      ++cluster_votes[c];
    }
    for (size_t c = 0; c < cluster_votes.size(); ++c) {
      if (cluster_votes[c] > 0 &&
          (best_cluster < 0 || cluster_votes[c] > cluster_votes[best_cluster])) {
        best_cluster = static_cast<int>(c);
      }
    }
    double angle;
    if (best_cluster >= 0) {
      angle = motion.clusters[best_cluster].direction_rad;
    } else {
      s.as.clear();
      for (int i : inside) s.as.push_back(motion.vectors[i].direction_rad);
      angle = CircularMedian(s.as, s.as.front(), &s.scratch);
    }
    s.CreateMaster(motion, inside, centre, angle);
  }
  s.DeleteEmptyMasters();
  timings_.init_ms += watch.ElapsedMs();
}

const std::vector<MasterInfo>& StackManager::masters() const { return impl_->infos; }

const MasterInfo* StackManager::FindMaster(int id) const {
  const int m = impl_->IndexOfMaster(id);
  return m >= 0 ? &impl_->infos[m] : nullptr;
}

cv::Mat StackManager::StackedImage(int id) {
  const int m = impl_->IndexOfMaster(id);
  if (m < 0 || impl_->states[m].stack->height() == 0) return {};
  return impl_->states[m].stack->Stacked();
}

int StackManager::MasterOfTrack(int64_t track_id) const {
  auto it = impl_->links.find(track_id);
  return it == impl_->links.end() ? -1 : it->second.master_id;
}

size_t StackManager::memory_bytes() const {
  size_t bytes = 0;
  for (const auto& st : impl_->states) bytes += st.stack->memory_bytes();
  for (const auto& st : impl_->pool) bytes += st->memory_bytes();
  bytes += impl_->links.size() * (sizeof(int64_t) + sizeof(Impl::Link));
  return bytes;
}

void StackManager::set_median_kernel(MedianKernel kernel) {
  impl_->kernel = kernel;
  for (auto& st : impl_->states) st.stack->set_median_kernel(kernel);
  for (auto& st : impl_->pool) st->set_median_kernel(kernel);
}

size_t StackManager::tracked_links() const { return impl_->links.size(); }

// ------------------------------------------------------------- rendering

cv::Scalar MasterColor(int id) {
  static const cv::Scalar kPalette[] = {{255, 0, 0},   {255, 0, 255},  {0, 255, 255}, {0, 165, 255},
                                        {0, 255, 0},   {255, 255, 0},  {128, 0, 255}, {0, 0, 255},
                                        {255, 128, 0}, {128, 255, 128}};
  return kPalette[static_cast<size_t>(std::abs(id)) % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

bool RenderStackView(const cv::Mat& gray, const MotionFrame& motion, int master_id, int zoom,
                     StackManager* manager, cv::Mat* view_bgr) {
  AEROSTACK_CHECK(manager != nullptr && view_bgr != nullptr);
  const MasterInfo* info = manager->FindMaster(master_id);
  if (info == nullptr || info->stack_height == 0 || gray.empty()) return false;
  const cv::Mat stacked = manager->StackedImage(master_id);
  if (stacked.empty()) return false;
  zoom = std::clamp(zoom, 1, 8);
  const cv::Size size = stacked.size();
  cv::Mat original;
  cv::warpAffine(gray, original, cv::Mat(OpenCvMapFromBoxConvention(info->image_from_stack)), size,
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 cv::Scalar(kOutsideFill));
  const int gap = 4;
  view_bgr->create(size.height * zoom, 2 * size.width * zoom + gap, CV_8UC3);
  view_bgr->setTo(cv::Scalar(255, 255, 255));
  const cv::Mat* panels[2] = {&original, &stacked};
  const Affine2 stack_from_image = Invert(info->image_from_stack);
  const cv::Scalar colour = MasterColor(master_id);
  for (int p = 0; p < 2; ++p) {
    cv::Mat big, big_bgr;
    cv::resize(*panels[p], big, size * zoom, 0, 0, cv::INTER_NEAREST);
    cv::cvtColor(big, big_bgr, cv::COLOR_GRAY2BGR);
    const int x0 = p * (size.width * zoom + gap);
    big_bgr.copyTo((*view_bgr)(cv::Rect(x0, 0, big.cols, big.rows)));
    auto to_view = [&](cv::Point2d image_point) {
      const cv::Point2d s = Apply(stack_from_image, image_point);
      return cv::Point(static_cast<int>(std::lround(x0 + s.x * zoom)),
                       static_cast<int>(std::lround(s.y * zoom)));
    };
    for (const MotionVector& v : motion.vectors) {
      if (manager->MasterOfTrack(v.track_id) != master_id || !Finite(v)) continue;
      cv::circle(*view_bgr, to_view(v.position), std::max(1, zoom), colour, cv::FILLED);
    }
    const cv::Point c = to_view(info->position);
    const int arm = 4 * zoom;
    cv::line(*view_bgr, c - cv::Point(arm, 0), c + cv::Point(arm, 0), colour,
             std::max(1, zoom / 2));
    cv::line(*view_bgr, c - cv::Point(0, arm), c + cv::Point(0, arm), colour,
             std::max(1, zoom / 2));
  }
  return true;
}

}  // namespace aerostack
