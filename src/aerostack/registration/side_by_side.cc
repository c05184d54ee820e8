#include "aerostack/registration/side_by_side.h"

#include <atomic>
#include <opencv2/core/utility.hpp>
#include <thread>

namespace aerostack {

void RunSideBySide(const std::function<void()>& own, const std::function<void()>& other) {
  if (cv::getNumThreads() <= 1) {
    own();
    other();
    return;
  }
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<bool> own_taken{false}, other_taken{false};
  // Two chunks; whichever thread runs one takes the step that is its to
  // take: `own` only on the caller, `other` by the first thread to claim it.
  cv::parallel_for_(
      cv::Range(0, 2),
      [&](const cv::Range& range) {
        for (int chunk = range.start; chunk < range.end; ++chunk) {
          if (std::this_thread::get_id() == caller && !own_taken.exchange(true)) {
            own();
          } else if (!other_taken.exchange(true)) {
            other();
          }
        }
      },
      2);
  if (!own_taken.exchange(true)) own();
  if (!other_taken.exchange(true)) other();
}

}  // namespace aerostack
