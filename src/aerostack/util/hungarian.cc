#include "aerostack/util/hungarian.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerostack/util/error.h"

namespace aerostack {

std::vector<AssignmentPair> MaxWeightAssignment(const std::vector<double>& weights,
                                                const std::vector<char>& allowed, int rows,
                                                int cols) {
  AEROSTACK_CHECK(rows >= 0 && cols >= 0);
  const size_t size = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  AEROSTACK_CHECK(weights.size() == size && allowed.size() == size);
  std::vector<AssignmentPair> result;
  if (rows == 0 || cols == 0) return result;

  double max_weight = 0.0;
  bool any_allowed = false;
  for (size_t i = 0; i < size; ++i) {
    if (!allowed[i]) continue;
    AEROSTACK_CHECK_MSG(std::isfinite(weights[i]) && weights[i] >= 0.0,
                        "assignment weights must be finite and >= 0");
    max_weight = std::max(max_weight, weights[i]);
    any_allowed = true;
  }
  if (!any_allowed) return result;

  // Square cost matrix, 1-based as in the classic potentials formulation:
  // cost(i, j) = max_weight - w(i, j) for allowed pairs, max_weight otherwise.
  const int n = std::max(rows, cols);
  auto cost = [&](int i, int j) {  // 1-based
    if (i <= rows && j <= cols) {
      const size_t k = static_cast<size_t>(i - 1) * cols + (j - 1);
      if (allowed[k]) return max_weight - weights[k];
    }
    return max_weight;
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0), min_to(n + 1);
  std::vector<int> row_of_col(n + 1, 0), way(n + 1, 0);
  std::vector<char> used(n + 1);
  for (int i = 1; i <= n; ++i) {
    row_of_col[0] = i;
    int j0 = 0;
    std::fill(min_to.begin(), min_to.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = row_of_col[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double reduced = cost(i0, j) - u[i0] - v[j];
        if (reduced < min_to[j]) {
          min_to[j] = reduced;
          way[j] = j0;
        }
        if (min_to[j] < delta) {
          delta = min_to[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[row_of_col[j]] += delta;
          v[j] -= delta;
        } else {
          min_to[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col[j0] != 0);
    do {
      const int j1 = way[j0];
      row_of_col[j0] = row_of_col[j1];
      j0 = j1;
    } while (j0 != 0);
  }

  for (int j = 1; j <= cols; ++j) {
    const int i = row_of_col[j];
    if (i < 1 || i > rows) continue;
    if (!allowed[static_cast<size_t>(i - 1) * cols + (j - 1)]) continue;
    result.push_back({i - 1, j - 1});
  }
  std::sort(result.begin(), result.end(),
            [](const AssignmentPair& a, const AssignmentPair& b) { return a.row < b.row; });
  return result;
}

double AssignmentWeight(const std::vector<double>& weights, int cols,
                        const std::vector<AssignmentPair>& pairs) {
  double sum = 0.0;
  for (const auto& p : pairs) sum += weights[static_cast<size_t>(p.row) * cols + p.col];
  return sum;
}

}  // namespace aerostack
