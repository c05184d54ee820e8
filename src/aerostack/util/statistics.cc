#include "aerostack/util/statistics.h"

#include <algorithm>

#include "aerostack/util/error.h"

namespace aerostack {

double Median(std::vector<double>* values) {
  AEROSTACK_CHECK(values != nullptr && !values->empty());
  auto& v = *values;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

}  // namespace aerostack
