// Real AdaBoost over shallow decision trees (paper Sec. 3.3: "Real AdaBoost",
// boosted decision trees; METHOD.md item 5 "Boosting"), written here for
// determinism and a fast early-exit evaluation (cv::ml::Boost has neither).
//
// Training (Schapire & Singer 1999; Friedman, Hastie & Tibshirani 2000; the
// quantised split search of Dollar's adaBoostTrain/binaryTreeTrain):
//   * features are quantised into `num_bins` equal-width bins between their
//     minimum and maximum over the training set (edges e_k = min + k * step);
//   * initial weights balance the classes: w_i = 1 / (2 N_{y_i});
//   * each weak learner is a complete tree of depth `depth`, grown greedily
//     level by level; a node splits on x_f >= e_k (right) choosing (f, k)
//     that minimise Z = sum over both children of 2 sqrt(W+ W-);
//   * leaf output h = 1/2 ln((W+ + eps) / (W- + eps)) with the normalised
//     weights (sum 1) of the samples reaching the leaf;
//   * w_i <- w_i exp(-y_i h(x_i)), then normalised to sum 1.
// The strong score is H(x) = sum_t h_t(x); H > 0 favours the positive class.
// Ties in Z are broken by the smaller feature index, then the smaller bin, so
// training is deterministic and independent of the number of threads.
//
// Evaluation reads features through offsets (ChannelImage lookups), and a
// constant soft cascade (Dollar's acfDetect1: stop as soon as the running sum
// H_t <= cascade_threshold) rejects most background windows after few trees.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace aerostack {

class OptionSet;

struct BoostOptions {
  static constexpr const char* kSection = "boost";
  // Number of weak learners T (project default, METHOD.md item 5 [GUESS];
  // Dollar's toolbox uses 128 per stage up to 2048).
  int num_weak = 256;
  // Tree depth; the paper's BDT and the toolbox use depth 2.
  int depth = 2;
  // Quantisation bins for the split search (toolbox nBins = 256).
  int num_bins = 256;
  // eps of the leaf output on normalised weights; bounds |h| by ~1/2 ln(1/eps)
  // [GUESS: about one sample's weight in a set of 10^4].
  double leaf_epsilon = 1e-4;
  void DescribeFields(OptionSet* set);
  void Check() const;
};

// Training samples: row-major N x F features and labels +1 / -1.
struct SampleSet {
  int num_features = 0;
  std::vector<float> features;
  std::vector<int8_t> labels;
  int size() const { return static_cast<int>(labels.size()); }
  const float* row(int i) const { return features.data() + static_cast<size_t>(i) * num_features; }
  void Add(const float* x, int label);
  void Append(const SampleSet& other);
};

// A sequence of complete trees of equal depth, stored flat. Tree t has
// 2^depth - 1 split nodes in breadth-first order (node n has children 2n+1
// and 2n+2) and 2^depth leaves.
class BoostedTrees {
 public:
  BoostedTrees() = default;
  BoostedTrees(int depth, int num_features) : depth_(depth), num_features_(num_features) {}

  int depth() const { return depth_; }
  int num_features() const { return num_features_; }
  int num_trees() const { return static_cast<int>(leaf_value_.size()) >> depth_; }
  int nodes_per_tree() const { return (1 << depth_) - 1; }

  // Appends one tree: nodes_per_tree() split features and thresholds, then
  // 2^depth leaf values.
  void AddTree(const int32_t* features, const float* thresholds, const float* leaves);
  void Truncate(int num_trees);

  // Full score H(x); feature f is x[offsets[f]] (offsets == nullptr: x[f]).
  double Score(const float* x, const int32_t* offsets = nullptr) const;
  // Soft cascade: accumulates tree by tree and stops at the first t with
  // H_t <= cascade_threshold. Returns true iff the window survived all trees;
  // *score is then the full H(x), else the partial sum at the exit.
  bool ScoreCascade(const float* x, const int32_t* offsets, double cascade_threshold,
                    double* score) const;

  const std::vector<int32_t>& node_feature() const { return node_feature_; }
  const std::vector<float>& node_threshold() const { return node_threshold_; }
  const std::vector<float>& leaf_value() const { return leaf_value_; }
  bool operator==(const BoostedTrees&) const = default;

 private:
  int Leaf(int tree, const float* x, const int32_t* offsets) const;
  int depth_ = 2;
  int num_features_ = 0;
  std::vector<int32_t> node_feature_;
  std::vector<float> node_threshold_;  // right child iff x >= threshold
  std::vector<float> leaf_value_;
};

struct BoostSummary {
  std::vector<double> training_error;  // after each weak learner, at H > 0
  std::vector<double> z;               // normaliser Z of each weak learner
};

// Trains T = options.num_weak weak learners on `samples` (needs both classes).
// Uses all cores for the split search; the result does not depend on them.
BoostedTrees TrainRealAdaBoost(const BoostOptions& options, const SampleSet& samples,
                               BoostSummary* summary = nullptr);

}  // namespace aerostack
