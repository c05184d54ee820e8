#include "aerostack/stacking/kmeans.h"

#include <limits>
#include <opencv2/core.hpp>

#include "aerostack/util/error.h"

namespace aerostack {

void KMeans(const std::vector<cv::Vec4d>& points, int iterations, std::vector<cv::Vec4d>* centres,
            std::vector<int>* labels) {
  AEROSTACK_CHECK(centres != nullptr && labels != nullptr && !centres->empty());
  const int n = static_cast<int>(points.size());
  const int k = static_cast<int>(centres->size());
  labels->assign(static_cast<size_t>(n), 0);
  std::vector<int>& label = *labels;
  for (int iter = 0; iter < iterations; ++iter) {
    bool changed = iter == 0;
    for (int j = 0; j < n; ++j) {
      const cv::Vec4d& f = points[j];
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int g = 0; g < k; ++g) {
        const double d = cv::norm(f - (*centres)[g], cv::NORM_L2SQR);
        if (d < best_d) {
          best_d = d;
          best = g;
        }
      }
      if (label[j] != best) changed = true;
      label[j] = best;
    }
    if (!changed) break;
    std::vector<cv::Vec4d> sums(static_cast<size_t>(k), cv::Vec4d(0, 0, 0, 0));
    std::vector<int> counts(static_cast<size_t>(k), 0);
    for (int j = 0; j < n; ++j) {
      sums[label[j]] += points[j];
      ++counts[label[j]];
    }
    for (int g = 0; g < k; ++g) {
      if (counts[g] > 0) (*centres)[g] = sums[g] * (1.0 / counts[g]);
    }
  }
}

}  // namespace aerostack
