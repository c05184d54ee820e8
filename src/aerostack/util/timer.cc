#include "aerostack/util/timer.h"

namespace aerostack {

void StageTimes::Add(const std::string& stage, double ms) { totals_[stage] += ms; }

double StageTimes::Total(const std::string& stage) const {
  auto it = totals_.find(stage);
  return it == totals_.end() ? 0.0 : it->second;
}

void StageTimes::Merge(const StageTimes& other) {
  for (const auto& [k, v] : other.totals_) totals_[k] += v;
}

}  // namespace aerostack
