// Single-linkage clustering of motion vectors on position and velocity (paper
// Sec. 3.2, ref 48; METHOD.md item 3).
//
// Vectors i and j are linked iff |p_i - p_j| <= max_distance and
// |v_i - v_j| <= max_velocity_difference (both Euclidean, conjunctive);
// clusters are the connected components of this threshold graph (equal to
// cutting the single-linkage dendrogram / minimum spanning tree there).
//
// Union-find (union by size, path halving) over a uniform grid of cell side
// max_distance: only the 3x3 neighbouring cells can hold a linked vector, so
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
              double max_distance, double max_velocity_difference, std::vector<int>* labels);

 private:
  int Find(int i);
  std::vector<int> parent_, size_;
  std::vector<int64_t> keys_;
  std::vector<int> order_;
  std::vector<int> root_label_;
};

}  // namespace aerostack
