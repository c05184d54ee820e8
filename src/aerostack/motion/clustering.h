// Single-linkage clustering of motion vectors on position and velocity (paper
// Sec. 3.2, ref 48; METHOD.md item 3).
//
// Vectors i and j are linked iff |v_i - v_j| <= max_velocity_difference and
// their offset d = p_i - p_j lies in an ellipse aligned with their common
// direction u = (v_i + v_j) / |v_i + v_j|:
//   (d . u)^2 / max_along^2 + (d x u)^2 / max_distance^2 <= 1,
// with max_along >= max_distance (vehicles are long along their motion; a
// bus carries clusters of corners metres apart). max_along = max_distance,
// or v_i + v_j = 0, is the Euclidean |d| <= max_distance of METHOD.md.
// Clusters are the connected components of this threshold graph (equal to
// cutting the single-linkage dendrogram / minimum spanning tree there).
//
// Union-find (union by size, path halving) over a uniform grid of cell side
// max_along: only the 3x3 neighbouring cells can hold a linked vector, so
// the result equals the brute-force components exactly. Labels are 0..C-1,
// numbered in order of each component's smallest member index
// (deterministic).
#pragma once

#include <cstdint>
#include <opencv2/core/types.hpp>
#include <vector>

namespace aerostack {

class SingleLinkage {
 public:
  // Fills labels[i] for every vector and returns the number of clusters.
  int Cluster(const std::vector<cv::Point2d>& positions, const std::vector<cv::Point2d>& velocities,
              double max_distance, double max_along, double max_velocity_difference,
              std::vector<int>* labels);

 private:
  int Find(int i);
  std::vector<int> parent_, size_;
  std::vector<int64_t> keys_;
  std::vector<int> order_;
  std::vector<int> root_label_;
};

}  // namespace aerostack
