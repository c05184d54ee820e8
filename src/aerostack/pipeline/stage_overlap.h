// Overlaps the pipeline's two halves across frames on two threads: while
// frame t is stacked and detected (Pipeline::ProcessDetection) on the
// caller's thread, frame t+1's registration, motion vectors and clusters
// (Pipeline::ProcessMotion) run on a worker thread.
//
// The motion stage of frame t+1 depends only on the motion stage's own state
// after frame t (its tracks, and the motion vectors of t as hints for the
// dense corner pass), never on stacks or detections, so every frame's result
// is the one frame-by-frame Pipeline::Process gives, and results come out in
// frame order, one frame later. Frame t's image is kept until its result is
// handed out.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <opencv2/core/mat.hpp>
#include <thread>

#include "aerostack/pipeline/pipeline.h"

namespace aerostack {

class StageOverlap {
 public:
  // Reads the next frame into *frame, the input's index of it into *index
  // (leave < 0 for the pipeline's own count) and its timestamp into *time_s
  // (s since the first frame; leave < 0 for frame / fps); false at the end
  // of the input.
  using ReadFn = std::function<bool(cv::Mat* frame, int* index, double* time_s)>;

  // Overlaps when the pipeline's config asks for it (Overlaps()), else runs
  // frame by frame with Pipeline::Process and starts no thread. `pipeline`
  // must outlive this object.
  explicit StageOverlap(Pipeline* pipeline);
  ~StageOverlap();
  StageOverlap(const StageOverlap&) = delete;
  StageOverlap& operator=(const StageOverlap&) = delete;

  // Reads as many frames as needed (one ahead when overlapping) and hands
  // out the next finished frame: its image in *frame, its result in *result
  // (result->frame is the index the read gave, when it gave one). False when
  // every frame read has been handed out and the input has ended. An
  // exception of either half is rethrown here.
  bool Next(const ReadFn& read, cv::Mat* frame, FrameResult* result);

  // pipeline.overlap_stages, unless pipeline.threads = 1 (one thread asked
  // for) or registration.threads > 0 (that stage would change OpenCV's
  // process-wide thread count while the other half runs).
  static bool Overlaps(const PipelineConfig& config);
  bool overlapping() const { return overlap_; }

 private:
  struct Slot {
    cv::Mat frame;
    int index = -1;
    double time_s = -1;
    FrameResult result;
  };
  void StartMotion(Slot* slot);
  // Waits until the worker is idle and takes its error (null without one).
  std::exception_ptr WaitIdle();
  void WaitMotion();
  void Loop();

  Pipeline* pipeline_;
  bool overlap_;
  Slot slots_[2];
  Slot* pending_ = nullptr;  // motion done, detection not yet
  bool input_ended_ = false;
  std::exception_ptr deferred_error_;  // of a read or a motion half, raised later
  // Worker thread state.
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable cv_;
  Slot* job_ = nullptr;  // slot whose motion half the worker runs
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
};

}  // namespace aerostack
