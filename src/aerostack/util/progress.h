// A progress line ("frames 120/400  31.2 fps  ETA 9 s") on stderr, drawn only
// when stderr is a terminal and at most a few times per second.
#pragma once

#include <chrono>
#include <string>

namespace aerostack {

class ProgressLine {
 public:
  // total <= 0 means unknown (no ETA). `label` names the unit ("frames").
  ProgressLine(std::string label, long long total);
  ~ProgressLine();  // finishes the line
  void Update(long long done);
  void Finish();
  // Forces drawing even when stderr is no terminal (tests).
  void set_enabled(bool enabled) { enabled_ = enabled; }

 private:
  std::string label_;
  long long total_;
  long long done_ = 0;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace aerostack
