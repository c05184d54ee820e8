#include "aerostack/pipeline/read_ahead.h"

#include <utility>

namespace aerostack {

ReadAhead::ReadAhead(FrameSource* source, size_t depth) : source_(source), depth_(depth) {
  thread_ = std::thread([this] { Loop(); });
}

ReadAhead::~ReadAhead() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

bool ReadAhead::Next(cv::Mat* frame, int* index, double* time_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !queue_.empty() || done_; });
  if (queue_.empty()) {
    if (error_) std::rethrow_exception(error_);
    return false;
  }
  *frame = std::move(queue_.front().image);
  *index = queue_.front().index;
  *time_s = queue_.front().time_s;
  queue_.pop_front();
  cv_.notify_all();
  return true;
}

void ReadAhead::Loop() {
  try {
    for (;;) {
      cv::Mat frame;
      if (!source_->Read(&frame)) break;
      const int index = source_->frame_index();
      const double time_s = source_->frame_time_s();
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return queue_.size() < depth_ || stop_; });
      if (stop_) break;
      queue_.push_back({std::move(frame), index, time_s});
      cv_.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = true;
  cv_.notify_all();
}

}  // namespace aerostack
