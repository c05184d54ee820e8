// Exact maximum-weight one-to-one assignment (Hungarian / Munkres method),
// used to map detections to ground truth per frame (METHOD.md item 1.2,
// Kasturi et al. TPAMI 2009; F4DE common/lib/BipartiteMatch.pm) and tracks
// to detections (tracking/tracker.h).
//
// Input: a rows x cols weight matrix (row-major) and a mask of allowed pairs.
// Output: a matching (each row and each column used at most once) of allowed
// pairs whose total weight is maximal. Rows and columns may stay unmatched.
//
// Method: the matrix is padded to n x n, n = max(rows, cols), with weight 0
// for padding and forbidden pairs, and the O(n^3) shortest-augmenting-path
// form of the Hungarian algorithm (row-by-row, with dual potentials) solves
// the perfect assignment of minimum cost c = W_max - w. Pairs that landed on a
// forbidden or padding entry are dropped. This is exact for non-negative
// allowed weights: every partial matching extends to a perfect one with zero
// entries, so the maximal perfect assignment restricted to allowed pairs is a
// maximal partial matching. Allowed weights must therefore be >= 0 (IoU is).
//
// Ties between equal-total matchings are broken deterministically (the
// result depends only on the matrix), not by any documented rule.
#pragma once

#include <vector>

namespace aerostack {

struct AssignmentPair {
  int row = -1;
  int col = -1;
};

// `weights` and `allowed` have rows*cols entries, row-major. Allowed weights
// must be finite and >= 0 (AEROSTACK_CHECK). Returns the matched pairs sorted
// by row.
std::vector<AssignmentPair> MaxWeightAssignment(const std::vector<double>& weights,
                                                const std::vector<char>& allowed, int rows,
                                                int cols);

// Sum of weights over `pairs`.
double AssignmentWeight(const std::vector<double>& weights, int cols,
                        const std::vector<AssignmentPair>& pairs);

}  // namespace aerostack
