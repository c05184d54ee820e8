#include "aerostack/io/frame_timing.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace aerostack {

void AddToRanges(int index, std::vector<FrameRange>* ranges) {
  if (!ranges->empty() && ranges->back().last + 1 == index) {
    ranges->back().last = index;
  } else {
    ranges->push_back({index, index});
  }
}

long long CountFrames(const std::vector<FrameRange>& ranges) {
  long long n = 0;
  for (const auto& r : ranges) n += static_cast<long long>(r.last) - r.first + 1;
  return n;
}

std::string FormatFrameRanges(const std::vector<FrameRange>& ranges, size_t max_items) {
  std::string out;
  for (size_t i = 0; i < ranges.size() && i < max_items; ++i) {
    if (i > 0) out += ", ";
    const FrameRange& r = ranges[i];
    out += r.first == r.last ? fmt::format("{}", r.first) : fmt::format("{}-{}", r.first, r.last);
  }
  if (ranges.size() > max_items) out += fmt::format(" and {} more", ranges.size() - max_items);
  return out;
}

void FrameTimingMonitor::Add(int index, double time_s) {
  if (last_index_ >= 0 && index > last_index_) {
    intervals_.push_back(
        {static_cast<float>((time_s - last_time_s_) / (index - last_index_)), last_index_});
  }
  last_index_ = index;
  last_time_s_ = time_s;
}

FrameTimingReport FrameTimingMonitor::Report() const {
  FrameTimingReport r;
  r.intervals = static_cast<long long>(intervals_.size());
  if (intervals_.empty()) return r;
  std::vector<float> d;
  d.reserve(intervals_.size());
  double sum = 0;
  for (const auto& i : intervals_) {
    d.push_back(i.per_step_s);
    sum += i.per_step_s;
  }
  const auto q = d.begin() + static_cast<std::ptrdiff_t>((d.size() - 1) / 4);
  std::nth_element(d.begin(), q, d.end());
  r.base_interval_s = *q;
  r.mean_interval_s = sum / static_cast<double>(d.size());
  const double base = r.base_interval_s;
  for (const auto& i : intervals_) {
    if (std::abs(i.per_step_s - base) > kIrregularShare * base) ++r.irregular;
    if (i.per_step_s > kGapFactor * base) {
      ++r.gaps;
      AddToRanges(i.after_frame, &r.gap_after);
    }
    if (i.per_step_s > r.longest_interval_s) {
      r.longest_interval_s = i.per_step_s;
      r.longest_after_frame = i.after_frame;
    }
  }
  return r;
}

std::string FrameTimingReport::Message() const {
  if (!irregular_timing()) return "";
  std::string out = fmt::format(
      "irregular frame timing: {} of {} frame intervals differ from {:.1f} ms by more than {:.0f} "
      "%",
      irregular, intervals, 1000 * base_interval_s, 100 * kIrregularShare);
  if (gaps > 0) {
    out +=
        fmt::format("; {} gaps (longest {:.1f} ms after frame {}), after frames {}", gaps,
                    1000 * longest_interval_s, longest_after_frame, FormatFrameRanges(gap_after));
  }
  return out + fmt::format("; mean rate {:.2f} Hz; times follow the timestamps",
                           mean_interval_s > 0 ? 1.0 / mean_interval_s : 0.0);
}

}  // namespace aerostack
