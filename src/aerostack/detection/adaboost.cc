#include "aerostack/detection/adaboost.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {

void BoostOptions::DescribeFields(OptionSet* set) {
  set->Add("num_weak", &num_weak, "number of weak learners (trees) T", Range{1, 8192});
  set->Add("depth", &depth, "depth of each tree", Range{1, 6});
  set->Add("num_bins", &num_bins, "feature quantisation bins for the split search", Range{2, 256});
  set->Add("leaf_epsilon", &leaf_epsilon,
           "eps in h = 1/2 ln((W+ + eps)/(W- + eps)), on weights normalised to sum 1",
           Range{1e-12, 1.0});
}

void BoostOptions::Check() const { CheckFields(*this); }

void SampleSet::Add(const float* x, int label) {
  AEROSTACK_CHECK(label == 1 || label == -1);
  features.insert(features.end(), x, x + num_features);
  labels.push_back(static_cast<int8_t>(label));
}

void SampleSet::Append(const SampleSet& other) {
  AEROSTACK_CHECK(other.num_features == num_features);
  features.insert(features.end(), other.features.begin(), other.features.end());
  labels.insert(labels.end(), other.labels.begin(), other.labels.end());
}

void BoostedTrees::AddTree(const int32_t* features, const float* thresholds, const float* leaves) {
  const int nodes = nodes_per_tree();
  for (int n = 0; n < nodes; ++n) {
    AEROSTACK_CHECK(features[n] >= 0 && features[n] < num_features_);
  }
  node_feature_.insert(node_feature_.end(), features, features + nodes);
  node_threshold_.insert(node_threshold_.end(), thresholds, thresholds + nodes);
  leaf_value_.insert(leaf_value_.end(), leaves, leaves + (1 << depth_));
}

void BoostedTrees::Truncate(int num_trees) {
  if (num_trees >= this->num_trees()) return;
  node_feature_.resize(static_cast<size_t>(num_trees) * nodes_per_tree());
  node_threshold_.resize(static_cast<size_t>(num_trees) * nodes_per_tree());
  leaf_value_.resize(static_cast<size_t>(num_trees) << depth_);
}

inline int BoostedTrees::Leaf(int tree, const float* x, const int32_t* offsets) const {
  const int nodes = nodes_per_tree();
  const int32_t* feature = node_feature_.data() + static_cast<size_t>(tree) * nodes;
  const float* threshold = node_threshold_.data() + static_cast<size_t>(tree) * nodes;
  int n = 0;
  for (int d = 0; d < depth_; ++d) {
    const int f = offsets != nullptr ? offsets[feature[n]] : feature[n];
    n = 2 * n + 1 + (x[f] >= threshold[n] ? 1 : 0);
  }
  return n - nodes;
}

double BoostedTrees::Score(const float* x, const int32_t* offsets) const {
  double h = 0.0;
  const int trees = num_trees();
  for (int t = 0; t < trees; ++t)
    h += leaf_value_[(static_cast<size_t>(t) << depth_) + Leaf(t, x, offsets)];
  return h;
}

bool BoostedTrees::ScoreCascade(const float* x, const int32_t* offsets, double cascade_threshold,
                                double* score) const {
  double h = 0.0;
  const int trees = num_trees();
  for (int t = 0; t < trees; ++t) {
    h += leaf_value_[(static_cast<size_t>(t) << depth_) + Leaf(t, x, offsets)];
    if (h <= cascade_threshold) {
      *score = h;
      return false;
    }
  }
  *score = h;
  return true;
}

namespace {

struct NodeSplit {
  double z = std::numeric_limits<double>::infinity();
  int bin = -1;  // right child iff quantised value > bin
};

}  // namespace

BoostedTrees TrainRealAdaBoost(const BoostOptions& options, const SampleSet& samples,
                               BoostSummary* summary) {
  options.Check();
  const int n = samples.size();
  const int num_f = samples.num_features;
  AEROSTACK_CHECK(num_f > 0 && n > 0);
  int num_pos = 0;
  for (int8_t y : samples.labels) num_pos += y > 0 ? 1 : 0;
  const int num_neg = n - num_pos;
  if (num_pos == 0 || num_neg == 0) {
    throw Error("boosting needs positive and negative samples (got " + std::to_string(num_pos) +
                " positive, " + std::to_string(num_neg) + " negative)");
  }
  const int bins = options.num_bins;
  const int depth = options.depth;
  const int leaves = 1 << depth;

  // Quantisation: edges e_1..e_{B-1} per feature; q = number of edges <= x.
  std::vector<float> edges(static_cast<size_t>(num_f) * (bins - 1));
  std::vector<uint8_t> quantised(static_cast<size_t>(num_f) * n);
  tbb::parallel_for(tbb::blocked_range<int>(0, num_f), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f != r.end(); ++f) {
      float lo = samples.row(0)[f], hi = lo;
      for (int i = 1; i < n; ++i) {
        lo = std::min(lo, samples.row(i)[f]);
        hi = std::max(hi, samples.row(i)[f]);
      }
      float* e = edges.data() + static_cast<size_t>(f) * (bins - 1);
      const double step = (static_cast<double>(hi) - lo) / bins;
      for (int k = 1; k < bins; ++k) {
        e[k - 1] = hi > lo ? static_cast<float>(lo + k * step) : FLT_MAX;
      }
      uint8_t* q = quantised.data() + static_cast<size_t>(f) * n;
      for (int i = 0; i < n; ++i) {
        q[i] = static_cast<uint8_t>(std::upper_bound(e, e + bins - 1, samples.row(i)[f]) - e);
      }
    }
  });

  std::vector<double> weight(n);
  for (int i = 0; i < n; ++i) {
    weight[i] = samples.labels[i] > 0 ? 0.5 / num_pos : 0.5 / num_neg;
  }
  std::vector<double> strong(n, 0.0);
  std::vector<int> node_of(n);
  BoostedTrees model(depth, num_f);
  if (summary != nullptr) *summary = {};

  std::vector<int32_t> tree_feature((1 << depth) - 1);
  std::vector<float> tree_threshold((1 << depth) - 1);
  std::vector<float> tree_leaf(leaves);
  for (int t = 0; t < options.num_weak; ++t) {
    double total = 0.0;
    for (double w : weight) total += w;
    for (double& w : weight) w /= total;
    std::fill(node_of.begin(), node_of.end(), 0);

    for (int d = 0; d < depth; ++d) {
      const int level_nodes = 1 << d;
      // best[f * level_nodes + j]: best split of node j on feature f.
      std::vector<NodeSplit> best(static_cast<size_t>(num_f) * level_nodes);
      tbb::parallel_for(tbb::blocked_range<int>(0, num_f), [&](const tbb::blocked_range<int>& r) {
        std::vector<double> hist(static_cast<size_t>(level_nodes) * bins * 2);
        for (int f = r.begin(); f != r.end(); ++f) {
          std::fill(hist.begin(), hist.end(), 0.0);
          const uint8_t* q = quantised.data() + static_cast<size_t>(f) * n;
          for (int i = 0; i < n; ++i) {
            hist[(static_cast<size_t>(node_of[i]) * bins + q[i]) * 2 + (samples.labels[i] > 0)] +=
                weight[i];
          }
          for (int j = 0; j < level_nodes; ++j) {
            const double* h = hist.data() + static_cast<size_t>(j) * bins * 2;
            double tot_neg = 0.0, tot_pos = 0.0;
            int first_bin = bins, last_bin = -1;
            for (int b = 0; b < bins; ++b) {
              tot_neg += h[2 * b];
              tot_pos += h[2 * b + 1];
              if (h[2 * b] > 0.0 || h[2 * b + 1] > 0.0) {
                first_bin = std::min(first_bin, b);
                last_bin = b;
              }
            }
            NodeSplit& s = best[static_cast<size_t>(f) * level_nodes + j];
            double left_neg = 0.0, left_pos = 0.0;
            // Both children non-empty: split after a bin in [first_bin, last_bin).
            for (int b = 0; b < last_bin; ++b) {
              left_neg += h[2 * b];
              left_pos += h[2 * b + 1];
              if (b < first_bin) continue;
              const double right_neg = tot_neg - left_neg, right_pos = tot_pos - left_pos;
              const double z =
                  2.0 * (std::sqrt(left_pos * left_neg) +
                         std::sqrt(std::max(0.0, right_pos) * std::max(0.0, right_neg)));
              if (z < s.z) {
                s.z = z;
                s.bin = b;
              }
            }
          }
        }
      });
      for (int j = 0; j < level_nodes; ++j) {
        int best_f = -1;
        NodeSplit chosen;
        for (int f = 0; f < num_f; ++f) {
          const NodeSplit& s = best[static_cast<size_t>(f) * level_nodes + j];
          if (s.bin >= 0 && s.z < chosen.z) {
            chosen = s;
            best_f = f;
          }
        }
        const int node = level_nodes - 1 + j;
        if (best_f < 0) {
          tree_feature[node] = 0;
          tree_threshold[node] = FLT_MAX;  // no split: everything goes left
        } else {
          tree_feature[node] = best_f;
          tree_threshold[node] = edges[static_cast<size_t>(best_f) * (bins - 1) + chosen.bin];
        }
      }
      for (int i = 0; i < n; ++i) {
        const int node = level_nodes - 1 + node_of[i];
        const bool right = samples.row(i)[tree_feature[node]] >= tree_threshold[node];
        node_of[i] = 2 * node_of[i] + (right ? 1 : 0);
      }
    }

    std::vector<double> leaf_pos(leaves, 0.0), leaf_neg(leaves, 0.0);
    for (int i = 0; i < n; ++i) {
      (samples.labels[i] > 0 ? leaf_pos : leaf_neg)[node_of[i]] += weight[i];
    }
    const double eps = options.leaf_epsilon;
    double z = 0.0;
    for (int l = 0; l < leaves; ++l) {
      tree_leaf[l] = static_cast<float>(0.5 * std::log((leaf_pos[l] + eps) / (leaf_neg[l] + eps)));
      z += 2.0 * std::sqrt(leaf_pos[l] * leaf_neg[l]);
    }
    model.AddTree(tree_feature.data(), tree_threshold.data(), tree_leaf.data());

    int errors = 0;
    for (int i = 0; i < n; ++i) {
      const double h = tree_leaf[node_of[i]];
      const double y = samples.labels[i];
      strong[i] += h;
      weight[i] *= std::exp(-y * h);
      errors += (strong[i] > 0.0) != (y > 0) ? 1 : 0;
    }
    if (summary != nullptr) {
      summary->training_error.push_back(static_cast<double>(errors) / n);
      summary->z.push_back(z);
    }
  }
  return model;
}

}  // namespace aerostack
