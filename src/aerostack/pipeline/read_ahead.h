// Decodes frames on its own thread, a few frames ahead of the pipeline, so
// that decoding overlaps the pipeline's work (the command's reader, and
// the Python module's detect()).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <opencv2/core/mat.hpp>
#include <thread>

#include "aerostack/io/frame_source.h"

namespace aerostack {

class ReadAhead {
 public:
  // Starts reading `source` (which must outlive this object) into a queue of
  // at most `depth` frames.
  ReadAhead(FrameSource* source, size_t depth);
  // Stops the thread; frames still queued are dropped.
  ~ReadAhead();
  ReadAhead(const ReadAhead&) = delete;
  ReadAhead& operator=(const ReadAhead&) = delete;

  // The next frame; false at the end of the input. Rethrows a reader error
  // after the frames decoded before it. *index and *time_s: the source's
  // frame_index() and frame_time_s() of the frame.
  bool Next(cv::Mat* frame, int* index, double* time_s);

 private:
  void Loop();

  struct Frame {
    cv::Mat image;
    int index;
    double time_s;
  };
  FrameSource* source_;
  size_t depth_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Frame> queue_;
  bool done_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts after the members it uses exist
};

}  // namespace aerostack
