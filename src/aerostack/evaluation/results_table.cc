#include "aerostack/evaluation/results_table.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

bool IsCount(const std::string& metric) {
  return metric == "tp" || metric == "fp" || metric == "fn" || metric == "merged" ||
         metric == "split" || metric == "border_fp" || metric == "frames";
}

double ValueOf(const StoredRow& row, const std::string& metric) {
  PooledMetrics one;
  one.Add(row);
  return one.Value(metric);
}

// Orders label tuples by the first appearance of each label in its own
// position, so rows group by the first key, then the second, and so on.
class TupleOrder {
 public:
  explicit TupleOrder(size_t width) : rank_(width) {}
  void See(const std::vector<std::string>& tuple) {
    for (size_t i = 0; i < tuple.size(); ++i) rank_[i].emplace(tuple[i], rank_[i].size());
    if (std::find(tuples_.begin(), tuples_.end(), tuple) == tuples_.end()) tuples_.push_back(tuple);
  }
  std::vector<std::vector<std::string>> Sorted() const {
    std::vector<std::vector<std::string>> out = tuples_;
    std::stable_sort(out.begin(), out.end(), [&](const auto& a, const auto& b) {
      for (size_t i = 0; i < a.size(); ++i) {
        const size_t ra = rank_[i].at(a[i]), rb = rank_[i].at(b[i]);
        if (ra != rb) return ra < rb;
      }
      return false;
    });
    return out;
  }

 private:
  std::vector<std::map<std::string, size_t>> rank_;
  std::vector<std::vector<std::string>> tuples_;
};

std::string Join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : " ") + p;
  return out;
}

}  // namespace

bool HigherIsBetter(const std::string& metric) {
  return metric != "fp" && metric != "fn" && metric != "merged" && metric != "split" &&
         metric != "border_fp" && metric != "boxes_per_frame";
}

ResultsTable BuildResultsTable(const Experiment& experiment, const TableSpec& spec,
                               const std::vector<StoredRow>& rows) {
  ResultsTable table;
  table.title = spec.title;
  table.metric = spec.metric;
  table.row_keys = spec.rows;
  if (!spec.baseline_axis.empty()) table.baseline = spec.baseline_axis + "=" + spec.baseline_value;

  std::vector<int> column_axes;
  for (const auto& c : spec.columns) column_axes.push_back(experiment.AxisIndex(c));
  const int baseline_axis =
      spec.baseline_axis.empty() ? -1 : experiment.AxisIndex(spec.baseline_axis);
  int baseline_index = -1;
  if (baseline_axis >= 0) {
    const auto& values = experiment.axes[baseline_axis].values;
    for (size_t i = 0; i < values.size(); ++i)
      if (values[i].label == spec.baseline_value) baseline_index = static_cast<int>(i);
    AEROSTACK_CHECK(baseline_index >= 0);
  }

  const std::vector<Cell> cells = experiment.Cells();
  auto row_tuple = [&](const Cell& c) {
    std::vector<std::string> t;
    const SequenceSpec& seq = experiment.sequences[c.sequence];
    for (const std::string& key : spec.rows) {
      if (key == "preset") {
        t.push_back(seq.kind == SequenceSpec::Kind::kSimulated ? seq.preset : seq.name);
      } else if (key == "sequence") {
        t.push_back(seq.name);
      } else {
        t.push_back(c.labels[experiment.AxisIndex(key)]);
      }
    }
    return t;
  };
  auto column_tuple = [&](const Cell& c) {
    std::vector<std::string> t;
    for (int a : column_axes) t.push_back(c.labels[a]);
    return t;
  };
  TupleOrder row_order(spec.rows.size()), column_order(column_axes.size());
  for (const Cell& c : cells) {
    row_order.See(row_tuple(c));
    column_order.See(column_tuple(c));
  }
  table.row_labels = row_order.Sorted();
  const std::vector<std::vector<std::string>> columns = column_order.Sorted();
  for (const auto& c : columns) table.column_names.push_back(Join(c));
  auto index_of = [](const std::vector<std::vector<std::string>>& list, const auto& t) {
    return static_cast<int>(std::find(list.begin(), list.end(), t) - list.begin());
  };

  const size_t num_rows = table.row_labels.size(), num_cols = columns.size();
  table.cells.assign(num_rows, std::vector<TableCell>(num_cols));
  std::vector<std::set<int>> row_sequences(num_rows);
  std::map<std::string, const Cell*> cell_by_key;
  std::vector<std::pair<int, int>> position(cells.size());
  for (const Cell& c : cells) {
    const int r = index_of(table.row_labels, row_tuple(c));
    const int k = index_of(columns, column_tuple(c));
    position[c.index] = {r, k};
    ++table.cells[r][k].expected;
    table.cells[r][k].is_baseline =
        baseline_axis >= 0 && c.value_index[baseline_axis] == baseline_index;
    row_sequences[r].insert(c.sequence);
    cell_by_key[c.key] = &c;
  }
  for (const auto& s : row_sequences) table.row_sequences.push_back(static_cast<int>(s.size()));

  // Stored rows per experiment cell, and their values by (sequence, value indices).
  std::vector<PooledMetrics> pooled(num_rows * num_cols);
  std::vector<double> value_sum(num_rows * num_cols, 0.0);
  std::map<std::pair<int, std::vector<int>>, double> value_by_cell;
  std::vector<std::pair<const Cell*, double>> stored;
  for (const StoredRow& row : rows) {
    const auto it = cell_by_key.find(row.cell);
    if (it == cell_by_key.end()) continue;  // a row of an older grid
    const Cell& c = *it->second;
    const double v = ValueOf(row, spec.metric);
    const auto [r, k] = position[c.index];
    pooled[r * num_cols + k].Add(row);
    value_sum[r * num_cols + k] += v;
    value_by_cell[{c.sequence, c.value_index}] = v;
    stored.emplace_back(&c, v);
  }
  const bool higher = HigherIsBetter(spec.metric);
  for (const auto& [c, v] : stored) {
    const auto [r, k] = position[c->index];
    TableCell& cell = table.cells[r][k];
    if (baseline_axis < 0 || cell.is_baseline) continue;
    std::vector<int> partner = c->value_index;
    partner[baseline_axis] = baseline_index;
    const auto p = value_by_cell.find({c->sequence, partner});
    if (p == value_by_cell.end()) continue;
    ++cell.compared;
    if (higher ? v > p->second : v < p->second) ++cell.wins;
  }
  for (size_t r = 0; r < num_rows; ++r) {
    for (size_t k = 0; k < num_cols; ++k) {
      TableCell& cell = table.cells[r][k];
      const PooledMetrics& p = pooled[r * num_cols + k];
      cell.rows = p.rows;
      if (p.rows == 0) continue;
      cell.pooled = p.Value(spec.metric);
      cell.mean = value_sum[r * num_cols + k] / p.rows;
    }
  }
  return table;
}

std::string FormatMarkdownTable(const ResultsTable& table) {
  const bool count = IsCount(table.metric);
  std::string out;
  if (!table.title.empty()) out += table.title + "\n\n";
  std::vector<std::string> header = table.row_keys;
  header.push_back("sequences");
  header.insert(header.end(), table.column_names.begin(), table.column_names.end());
  if (table.column_names.empty()) header.push_back(table.metric);
  out += "|";
  for (const auto& h : header) out += " " + h + " |";
  out += "\n|";
  for (size_t i = 0; i < header.size(); ++i) out += "---|";
  out += "\n";
  for (size_t r = 0; r < table.row_labels.size(); ++r) {
    out += "|";
    for (const auto& l : table.row_labels[r]) out += " " + l + " |";
    out += fmt::format(" {} |", table.row_sequences[r]);
    for (const TableCell& cell : table.cells[r]) {
      std::string text;
      if (cell.rows == 0) {
        text = "-";
      } else {
        text = count ? fmt::format("{:.0f}", cell.pooled) : fmt::format("{:.3f}", cell.pooled);
        if (!count && cell.rows > 1) text += fmt::format(" / {:.3f}", cell.mean);
        if (!table.baseline.empty() && !cell.is_baseline) {
          text += fmt::format(" ({}/{})", cell.wins, cell.compared);
        }
        if (cell.rows < cell.expected) text += fmt::format(" [{} of {}]", cell.rows, cell.expected);
      }
      out += " " + text + " |";
    }
    out += "\n";
  }
  out += "\n" + table.metric +
         (count ? ": summed over each cell's runs"
                : ": pooled over each cell's runs (counts summed) / mean of the runs' values");
  if (!table.baseline.empty()) {
    out += fmt::format("; (k/n): k of the n runs that have a {} partner score {}", table.baseline,
                       HigherIsBetter(table.metric) ? "higher" : "lower");
  }
  out += ".\n";
  return out;
}

}  // namespace aerostack
