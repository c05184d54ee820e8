// Peak resident set size of this process, MB (getrusage ru_maxrss, which
// Linux reports in KiB). The one reader the benchmarks share.
#pragma once

#include <sys/resource.h>

namespace aerostack::bench {

inline double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

}  // namespace aerostack::bench
