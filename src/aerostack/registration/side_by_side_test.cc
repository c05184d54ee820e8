#include "aerostack/registration/side_by_side.h"

#include <gtest/gtest.h>

#include <atomic>
#include <opencv2/core/utility.hpp>
#include <thread>

namespace aerostack {
namespace {

// Each step runs exactly once and both have ended on return, `own` on the
// calling thread: on one thread, on two, and nested in a parallel loop (where
// OpenCV runs inner loops on the calling thread).
TEST(SideBySideTest, EachStepOnceAndOwnOnTheCaller) {
  const int threads_before = cv::getNumThreads();
  for (int threads : {1, 2}) {
    cv::setNumThreads(threads);
    for (int round = 0; round < 200; ++round) {
      std::atomic<int> own_runs{0}, other_runs{0};
      std::thread::id own_thread;
      const std::thread::id caller = std::this_thread::get_id();
      RunSideBySide(
          [&] {
            own_thread = std::this_thread::get_id();
            ++own_runs;
          },
          [&] { ++other_runs; });
      ASSERT_EQ(own_runs, 1) << threads << " threads";
      ASSERT_EQ(other_runs, 1) << threads << " threads";
      ASSERT_EQ(own_thread, caller);
    }
    std::atomic<int> own_runs{0}, other_runs{0};
    cv::parallel_for_(cv::Range(0, 8), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i)
        RunSideBySide([&] { ++own_runs; }, [&] { ++other_runs; });
    });
    EXPECT_EQ(own_runs, 8);
    EXPECT_EQ(other_runs, 8);
  }
  cv::setNumThreads(threads_before);
}

}  // namespace
}  // namespace aerostack
