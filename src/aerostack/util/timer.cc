#include "aerostack/util/timer.h"

#include <ctime>

namespace aerostack {

double CpuStopwatch::Now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

void StageTimes::Add(const std::string& stage, double ms) { totals_[stage] += ms; }

double StageTimes::Total(const std::string& stage) const {
  auto it = totals_.find(stage);
  return it == totals_.end() ? 0.0 : it->second;
}

void StageTimes::Merge(const StageTimes& other) {
  for (const auto& [k, v] : other.totals_) totals_[k] += v;
}

}  // namespace aerostack
