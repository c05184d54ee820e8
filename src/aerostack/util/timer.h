// Wall-clock timing per pipeline stage.
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace aerostack {

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  void Restart() { start_ = std::chrono::steady_clock::now(); }
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
        .count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Thread CPU time in milliseconds: stage times stay meaningful on a loaded
// machine (what the thread itself spent, not wall clock).
class CpuStopwatch {
 public:
  CpuStopwatch() { Restart(); }
  void Restart() { start_ = Now(); }
  double ElapsedMs() const { return Now() - start_; }

 private:
  static double Now();
  double start_ = 0;
};

// Accumulated milliseconds per named stage, in insertion order of first use.
class StageTimes {
 public:
  void Add(const std::string& stage, double ms);
  double Total(const std::string& stage) const;
  const std::map<std::string, double>& totals() const { return totals_; }
  void Merge(const StageTimes& other);

 private:
  std::map<std::string, double> totals_;
};

}  // namespace aerostack
