#include "aerostack/stacking/kmeans.h"
#include "aerostack/stacking/stack_manager_impl.h"
#include "aerostack/util/timer.h"

namespace aerostack {

using stacking_internal::CircularMedian;
using stacking_internal::Finite;
using stacking_internal::Rotate;

int StackManager::Impl::CreateMaster(const MotionFrame& motion, const std::vector<int>& members,
                                     cv::Point2d position, double angle) {
  MasterInfo info;
  info.id = next_id++;
  info.position = position;
  info.direction_rad = WrapAngle(angle);
  info.image_from_stack = ImageFromUprightPatch(position, info.direction_rad, options.AreaWidthPx(),
                                                options.AreaLengthPx());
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

bool StackManager::Impl::HoldsMostOfAMaster(const MotionFrame& motion,
                                            const std::vector<int>& members) {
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

void StackManager::Impl::KeepClosest(const MotionFrame& motion, cv::Point2d centre,
                                     std::vector<int>* members) {
  auto dist = [&](int i) { return cv::norm(motion.vectors[i].position - centre); };
  std::stable_sort(members->begin(), members->end(),
                   [&](int a, int b) { return dist(a) < dist(b); });
  if (static_cast<int>(members->size()) > options.max_vectors_per_master) {
    members->resize(static_cast<size_t>(options.max_vectors_per_master));
  }
}

void StackManager::Impl::InitializeByKMeans(const MotionFrame& motion, std::vector<int>* created) {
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
    std::vector<cv::Vec4d> features(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) features[j] = feature(members[j]);
    std::vector<cv::Vec4d> centres(static_cast<size_t>(k));
    for (int g = 0; g < k; ++g) {
      const int q = std::min(n - 1, static_cast<int>((g + 0.5) * n / k));
      centres[g] = features[q];
    }
    std::vector<int> label;
    KMeans(features, options.kmeans_iterations, &centres, &label);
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

}  // namespace aerostack
