// A resumable results store for experiment sweeps: one CSV file with one row
// per finished cell:
//   cell,sequence,<axis 1>,...,<axis n>,tp,fp,fn,precision,recall,f_score,n_moda,n_modp,
//   merged,seconds
// (merged: merged detections, metrics.h).
// Opening an existing file reads the finished cells, so a rerun skips them.
// Each row is appended with a single write(2) on an O_APPEND descriptor and
// fsync'ed, so an interruption loses at most the cells still running; a
// torn last line (no newline) is dropped on the next open. A file whose
// header does not match the experiment's axes is refused (aerostack::Error),
// never silently mixed.
#pragma once

#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "aerostack/evaluation/experiment.h"
#include "aerostack/evaluation/metrics.h"

namespace aerostack {

struct StoredRow {
  std::string cell;
  std::string sequence;
  std::vector<std::string> labels;        // per axis
  std::map<std::string, double> metrics;  // MetricNames() and "seconds"
};

class ResultsStore {
 public:
  // Creates the file with its header if missing. Throws aerostack::Error.
  ResultsStore(std::string path, std::vector<std::string> axis_names);
  ~ResultsStore();
  ResultsStore(const ResultsStore&) = delete;
  ResultsStore& operator=(const ResultsStore&) = delete;

  bool Has(const std::string& cell_key) const;
  // Thread-safe. Throws aerostack::Error if the write fails.
  void Append(const Cell& cell, const EvaluationResult& result, double seconds);
  // Rows read at open plus rows appended since, in file order.
  std::vector<StoredRow> Rows() const;
  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  std::string path_;
  std::vector<std::string> axis_names_;
  std::vector<std::string> columns_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::set<std::string> done_;
  std::vector<StoredRow> rows_;
};

// Reads the rows of a results file without changing it (a run may be
// appending to it): a torn last line is skipped. Throws aerostack::Error if
// the file is missing, unreadable or written for other axes.
std::vector<StoredRow> ReadResults(const std::string& path,
                                   const std::vector<std::string>& axis_names);

// Metrics of several stored rows pooled: counts (tp, fp, fn, merged) summed;
// precision, recall, f_score and n_moda computed from the summed counts
// (micro-averaged); n_modp the mean of the rows' values. A row without a
// merged column (hand-made rows) adds 0.
struct PooledMetrics {
  double tp = 0, fp = 0, fn = 0, merged = 0, split = 0, border_fp = 0, frames = 0, boxes = 0;
  double n_modp_sum = 0;
  int rows = 0;
  void Add(const StoredRow& row);
  // `metric` is one of MetricNames(); NaN without rows.
  double Value(const std::string& metric) const;
};

// CSV helpers (RFC 4180 quoting), exposed for tests.
std::string CsvField(const std::string& text);
std::vector<std::string> SplitCsvLine(const std::string& line);

}  // namespace aerostack
