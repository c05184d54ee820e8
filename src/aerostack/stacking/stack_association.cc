#include "aerostack/stacking/stack_manager_impl.h"

namespace aerostack {

using stacking_internal::CircularMedian;
using stacking_internal::Finite;
using stacking_internal::Rotate;

void StackManager::Impl::Unlink(int64_t track_id) {
  auto it = links.find(track_id);
  if (it == links.end()) return;
  const int m = IndexOfMaster(it->second.master_id);
  if (m >= 0) {
    auto& ids = infos[m].track_ids;
    ids.erase(std::remove(ids.begin(), ids.end(), track_id), ids.end());
  }
  links.erase(it);
}

void StackManager::Impl::LinkTo(int m, const MotionVector& v) {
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

void StackManager::Impl::Associate(const MotionFrame& motion) {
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

}  // namespace aerostack
