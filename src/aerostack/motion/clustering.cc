#include "aerostack/motion/clustering.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "aerostack/util/error.h"

namespace aerostack {

int SingleLinkage::Find(int i) {
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];
    i = parent_[i];
  }
  return i;
}

int SingleLinkage::Cluster(const std::vector<cv::Point2d>& positions,
                           const std::vector<cv::Point2d>& velocities, double max_distance,
                           double max_along, double max_velocity_difference,
                           std::vector<int>* labels) {
  AEROSTACK_CHECK(labels != nullptr && positions.size() == velocities.size());
  max_along = std::max(max_along, max_distance);
  const int n = static_cast<int>(positions.size());
  labels->assign(n, -1);
  if (n == 0) return 0;
  parent_.resize(n);
  std::iota(parent_.begin(), parent_.end(), 0);
  size_.assign(n, 1);

  // Grid cells of side `cell` keyed by (row, column), sorted.
  double min_x = positions[0].x, min_y = positions[0].y, max_x = min_x, max_y = min_y;
  for (const auto& p : positions) {
    AEROSTACK_CHECK(std::isfinite(p.x) && std::isfinite(p.y));
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  // Cells slightly larger than max_along, so that rounding cannot put two
  // linked vectors two cells apart, and at most ~1e9 cells per axis.
  const double extent = std::max(max_x - min_x, max_y - min_y);
  const double cell = std::max({max_along * (1.0 + 1e-9), extent * 1e-9, 1e-12});
  constexpr int64_t kStride = int64_t{1} << 31;
  auto col_of = [&](const cv::Point2d& p) { return static_cast<int64_t>((p.x - min_x) / cell); };
  auto row_of = [&](const cv::Point2d& p) { return static_cast<int64_t>((p.y - min_y) / cell); };
  keys_.resize(n);
  order_.resize(n);
  for (int i = 0; i < n; ++i) keys_[i] = row_of(positions[i]) * kStride + col_of(positions[i]);
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(),
            [&](int a, int b) { return keys_[a] < keys_[b] || (keys_[a] == keys_[b] && a < b); });

  const double d2 = max_distance * max_distance;
  const double a2 = max_along * max_along;
  const bool isotropic = max_along == max_distance;
  const double v2 = max_velocity_difference * max_velocity_difference;
  // d inside the ellipse: (d.u)^2 / a2 + (d x u)^2 / d2 <= 1 with u = s / |s|,
  // multiplied through by |s|^2 a2 d2 (no division, no square root).
  auto linked = [&](const cv::Point2d& dp, const cv::Point2d& s) {
    const double dd = dp.x * dp.x + dp.y * dp.y;
    if (dd <= d2) return true;
    if (isotropic || dd > a2) return false;
    const double s2 = s.x * s.x + s.y * s.y;
    if (!(s2 > 0)) return false;
    const double along = dp.x * s.x + dp.y * s.y, across = dp.x * s.y - dp.y * s.x;
    return along * along * d2 + across * across * a2 <= s2 * a2 * d2;
  };
  auto key_less = [&](int idx, int64_t key) { return keys_[idx] < key; };
  for (int i = 0; i < n; ++i) {
    const int64_t r = row_of(positions[i]);
    const int64_t c = col_of(positions[i]);
    for (int64_t nr = r - 1; nr <= r + 1; ++nr) {
      if (nr < 0) continue;
      const int64_t lo = nr * kStride + std::max<int64_t>(0, c - 1);
      const int64_t hi = nr * kStride + c + 1;
      auto it = std::lower_bound(order_.begin(), order_.end(), lo, key_less);
      for (; it != order_.end() && keys_[*it] <= hi; ++it) {
        const int j = *it;
        if (j <= i) continue;
        const cv::Point2d dv = velocities[i] - velocities[j];
        if (dv.x * dv.x + dv.y * dv.y > v2) continue;
        if (!linked(positions[i] - positions[j], velocities[i] + velocities[j])) continue;
        int a = Find(i), b = Find(j);
        if (a == b) continue;
        if (size_[a] < size_[b]) std::swap(a, b);
        parent_[b] = a;
        size_[a] += size_[b];
      }
    }
  }
  root_label_.assign(n, -1);
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const int root = Find(i);
    if (root_label_[root] < 0) root_label_[root] = count++;
    (*labels)[i] = root_label_[root];
  }
  return count;
}

}  // namespace aerostack
