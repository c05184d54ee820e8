#include "aerostack/pipeline/stage_overlap.h"

#include <utility>

namespace aerostack {

bool StageOverlap::Overlaps(const PipelineConfig& config) {
  return config.pipeline.overlap_stages && config.pipeline.threads != 1 &&
         config.registration.threads == 0;
}

StageOverlap::StageOverlap(Pipeline* pipeline)
    : pipeline_(pipeline), overlap_(Overlaps(pipeline->config())) {
  if (overlap_) worker_ = std::thread([this] { Loop(); });
}

StageOverlap::~StageOverlap() {
  if (!worker_.joinable()) return;
  WaitIdle();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void StageOverlap::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return job_ != nullptr || stop_; });
    if (stop_) return;
    Slot* slot = std::exchange(job_, nullptr);
    lock.unlock();
    std::exception_ptr error;
    try {
      pipeline_->ProcessMotion(slot->frame, &slot->result, slot->time_s);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    busy_ = false;
    cv_.notify_all();
  }
}

void StageOverlap::StartMotion(Slot* slot) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = slot;
    busy_ = true;
  }
  cv_.notify_all();
}

std::exception_ptr StageOverlap::WaitIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !busy_; });
  return std::exchange(error_, nullptr);
}

void StageOverlap::WaitMotion() {
  if (std::exception_ptr error = WaitIdle()) std::rethrow_exception(error);
}

bool StageOverlap::Next(const ReadFn& read, cv::Mat* frame, FrameResult* result) {
  if (!overlap_) {
    int index = -1;
    double time_s = -1;
    if (!read(frame, &index, &time_s)) return false;
    pipeline_->Process(*frame, result, time_s);
    if (index >= 0) result->frame = index;
    return true;
  }
  // A failed read ends the input; its error is raised once the frames read
  // before it are out, as frame-by-frame processing would.
  auto read_into = [&](Slot* slot) {
    slot->index = -1;
    slot->time_s = -1;
    if (input_ended_) return false;
    try {
      if (read(&slot->frame, &slot->index, &slot->time_s)) return true;
    } catch (...) {
      deferred_error_ = std::current_exception();
    }
    input_ended_ = true;
    return false;
  };
  if (pending_ == nullptr) {  // the first frame, or the input has ended
    if (deferred_error_) std::rethrow_exception(std::exchange(deferred_error_, nullptr));
    if (!read_into(&slots_[0])) {
      if (deferred_error_) std::rethrow_exception(std::exchange(deferred_error_, nullptr));
      return false;
    }
    pipeline_->ProcessMotion(slots_[0].frame, &slots_[0].result, slots_[0].time_s);
    pending_ = &slots_[0];
  }
  Slot* next = pending_ == &slots_[0] ? &slots_[1] : &slots_[0];
  const bool started = read_into(next);
  if (started) StartMotion(next);
  try {
    pipeline_->ProcessDetection(pending_->frame, &pending_->result);
  } catch (...) {
    if (started) WaitIdle();  // the next frame's error, if any, goes with this one
    pending_ = nullptr;
    input_ended_ = true;
    deferred_error_ = nullptr;
    throw;
  }
  *frame = pending_->frame;
  std::swap(*result, pending_->result);
  if (pending_->index >= 0) result->frame = pending_->index;
  pending_ = nullptr;
  if (started) {
    // A failure of frame t+1's motion half is raised after frame t is out.
    try {
      WaitMotion();
      pending_ = next;
    } catch (...) {
      deferred_error_ = std::current_exception();
      input_ended_ = true;
    }
  }
  return true;
}

}  // namespace aerostack
