// Order statistics shared by the stages.
#pragma once

#include <vector>

namespace aerostack {

// Median of `values`: the middle one for an odd count, the mean of the two
// middle ones for an even count. Reorders `values` (std::nth_element, O(n)).
// Requires a non-empty input.
double Median(std::vector<double>* values);

}  // namespace aerostack
