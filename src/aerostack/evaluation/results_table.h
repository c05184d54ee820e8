// Markdown tables of experiment results, one per [[table]] spec
// (experiment.h), e.g. one row per simulator preset, one
// column per method x stacking arrangement, f-score pooled over the seeds.
//
// Grouping. Each stored row belongs to the experiment cell of its key (rows
// of an older grid are left out). A table row groups the cells by the row
// keys: "preset" (the simulator preset of the cell's sequence; a file
// sequence is its own preset, named after it), "sequence", or a grid axis's
// value. A table column groups them by the values of the column axes. Axes
// that are neither rows nor columns are pooled as well.
//
// A table cell of stored rows r_1..r_n (n = sequences x pooled axis values):
//  * pooled: the metric of r_1..r_n pooled (PooledMetrics: tp, fp, fn and
//    merged summed, then P = TP/(TP+FP), R, f; N-MODP the mean);
//  * mean:   the mean of the n per-row values (e.g. the mean per-seed f);
//  * with a baseline "axis=value": in the columns of that axis's other
//    values, wins / compared, where compared counts the r_i whose partner
//    (the same sequence and labels but the baseline value on that axis) is
//    stored and wins those that beat their partner strictly. Larger is
//    better, except for fp, fn and merged (HigherIsBetter).
// Cells and rows keep the experiment's order (sequences in file order,
// axis values in file order); a cell with fewer stored rows than the
// experiment has cells there is marked partial.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "aerostack/evaluation/experiment.h"
#include "aerostack/evaluation/results_store.h"

namespace aerostack {

struct TableCell {
  int rows = 0;      // stored rows in the cell
  int expected = 0;  // experiment cells in the cell
  double pooled = std::numeric_limits<double>::quiet_NaN();
  double mean = std::numeric_limits<double>::quiet_NaN();
  bool is_baseline = false;  // in a column of the baseline value
  int wins = 0;              // see the header comment
  int compared = 0;
};

struct ResultsTable {
  std::string title;
  std::string metric;
  std::string baseline;                              // "axis=value", or empty
  std::vector<std::string> row_keys;                 // the spec's rows
  std::vector<std::vector<std::string>> row_labels;  // per row, one per key
  std::vector<int> row_sequences;                    // sequences in each row
  std::vector<std::string> column_names;             // column axis labels, space-joined
  std::vector<std::vector<TableCell>> cells;         // [row][column]
};

// False for fp, fn and merged (fewer is better), true for the others.
bool HigherIsBetter(const std::string& metric);

ResultsTable BuildResultsTable(const Experiment& experiment, const TableSpec& spec,
                               const std::vector<StoredRow>& rows);

// The title (if any), a markdown table and a one-line legend. Ratios have 3
// decimals and read "pooled / mean"; counts are the pooled sum. Cells of
// other values of the baseline axis add "(wins/compared)"; empty cells are
// "-", partial ones end in "[rows of expected]".
std::string FormatMarkdownTable(const ResultsTable& table);

}  // namespace aerostack
