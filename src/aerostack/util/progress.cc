#include "aerostack/util/progress.h"

#include <unistd.h>

#include <cstdio>

#include <fmt/core.h>

namespace aerostack {

ProgressLine::ProgressLine(std::string label, long long total)
    : label_(std::move(label)),
      total_(total),
      enabled_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressLine::~ProgressLine() { Finish(); }

void ProgressLine::Update(long long done) {
  done_ = done;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(250)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  std::string line = fmt::format("\r{} {}", label_, done);
  if (total_ > 0) line += fmt::format("/{}", total_);
  line += fmt::format("  {:.1f}/s", rate);
  if (total_ > 0 && rate > 0) line += fmt::format("  ETA {:.0f} s", (total_ - done) / rate);
  std::fprintf(stderr, "%s\033[K", line.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::Finish() {
  if (drawn_) {
    std::fprintf(stderr, "\n");
    drawn_ = false;
  }
}

}  // namespace aerostack
