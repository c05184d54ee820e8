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

// CSV helpers (RFC 4180 quoting), exposed for tests.
std::string CsvField(const std::string& text);
std::vector<std::string> SplitCsvLine(const std::string& line);

}  // namespace aerostack
