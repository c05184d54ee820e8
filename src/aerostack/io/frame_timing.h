// Frame timing of an input, judged from its frames' indices and timestamps,
// and the frame-range lists the reports use.
//
// Each pair of consecutive delivered frames (i0, t0), (i1, t1) gives the
// interval per index step d = (t1 - t0) / (i1 - i0), so a frame skipped
// because it did not decode (an index gap) is no timing irregularity. The
// base interval is the lower quartile of all d: the input's shortest common
// frame interval, robust to a few short outliers and still right when half
// the intervals are doubled (every third frame dropped). An interval is
// irregular when |d - base| > kIrregularShare * base, and a gap when
// d > kGapFactor * base.
#pragma once

#include <string>
#include <vector>

namespace aerostack {

// An inclusive range of frame indices.
struct FrameRange {
  int first = 0;
  int last = 0;
  bool operator==(const FrameRange&) const = default;
};

// Appends `index` to *ranges, extending the last range when `index` follows it.
void AddToRanges(int index, std::vector<FrameRange>* ranges);

// Frames in the ranges.
long long CountFrames(const std::vector<FrameRange>& ranges);

// "466, 1000-1004, 1200" with at most `max_items` ranges, then "and N more".
std::string FormatFrameRanges(const std::vector<FrameRange>& ranges, size_t max_items = 8);

// Share of the base interval by which an interval may differ and still be
// regular [GUESS]: four times the +-1 ms rounding of millisecond container
// timestamps at 60 Hz (6 %), far below a dropped frame (100 %).
inline constexpr double kIrregularShare = 0.25;
// An interval longer than this many base intervals is a gap (at least one
// frame's time is missing) [GUESS: halfway between one and two intervals].
inline constexpr double kGapFactor = 1.5;

struct FrameTimingReport {
  long long intervals = 0;            // pairs of consecutive delivered frames
  double base_interval_s = 0;         // lower quartile of the intervals per index step
  double mean_interval_s = 0;         // mean interval per index step
  long long irregular = 0;            // intervals differing from the base by > kIrregularShare
  long long gaps = 0;                 // intervals longer than kGapFactor * base
  double longest_interval_s = 0;      // per index step
  int longest_after_frame = -1;       // index of the frame before the longest interval
  std::vector<FrameRange> gap_after;  // indices of the frames before each gap
  bool irregular_timing() const { return irregular > 0; }
  // One line naming the irregularity ("" when the timing is regular).
  std::string Message() const;
};

// Collects (index, time) of the delivered frames; Report() judges them.
// Memory: 8 bytes per frame.
class FrameTimingMonitor {
 public:
  // `index` increases, `time_s` increases (the frame sources guarantee both).
  void Add(int index, double time_s);
  FrameTimingReport Report() const;

 private:
  struct Interval {
    float per_step_s;
    int after_frame;
  };
  std::vector<Interval> intervals_;
  int last_index_ = -1;
  double last_time_s_ = 0;
};

}  // namespace aerostack
