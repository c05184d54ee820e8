#include "aerostack/stacking/stack_manager_impl.h"
#include "aerostack/util/error.h"
#include "aerostack/util/timer.h"

namespace aerostack {

using stacking_internal::CircularMedian;
using stacking_internal::Finite;
using stacking_internal::Rotate;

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

std::unique_ptr<ImageStack> StackManager::Impl::TakeStack() {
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

void StackManager::Impl::DeleteEmptyMasters() {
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

void StackManager::Impl::DropLost() {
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

}  // namespace aerostack
