// Experiment descriptions for parameter sweeps (the paper's Sec. 5.1 and
// Fig. 11: f-score against H_min, stack area size, arrangement,
// initialisation), read from TOML and expanded into cells.
//
// File format (paths are relative to the current directory):
//
//   output_dir = "out/fig11b"      # results.csv and plots go here (required)
//   threads = 2                    # worker threads; 0 = all cores (default)
//   base_config = "paper.toml"     # optional config file applied first
//
//   [fixed]                        # assignments applied to every cell
//   detection.method = "segmentation"
//
//   [[sequence]]                   # a simulator preset ...
//   name = "urban-a"               # optional; default "<preset>-<seed>"
//   preset = "urban"               # every other key becomes simulation.<key>
//   frames = 300
//   seed = 1
//   width = 960
//   height = 540
//
//   [[sequence]]                   # ... or a video / image folder with GT
//   name = "egtest01"
//   input = "../shared/data/egtest01/egTest01.mp4"
//   gt = "../shared/data/egtest01/gt_single_target.txt"
//   one_based = false
//   gsd = "auto"                 # optional: estimate the GSD from the footage
//
//   [grid]                         # axes, expanded in file order
//   stacking.h_min = [10, 25, 50, 100, 250]
//   "pipeline.stacking" = ["accumulation", "mean", "median"]
//   area = [                       # a compound axis: each value is a named
//     { name = "100x300", x = 30000, group = "1:3",   # set of assignments;
//       stacking.area_width = 100, stacking.area_length = 300 },  # x: plot
//   ]                              # position, group: splits plot series
//
//   [[plot]]                       # optional; default: first axis against
//   x = "stacking.h_min"           # f_score, one line per value of the
//   series = ["pipeline.stacking"]   # second axis
//   metric = "f_score"             # tp fp fn precision recall f_score n_moda n_modp merged
//   title = "Fig. 11(b)"
//
//   [[table]]                      # optional; markdown tables of stored
//   rows = "preset"                # results (results_table.h): "preset"
//                                  # pools the sequences of one simulator
//                                  # preset, "sequence" keeps them apart,
//                                  # grid axes split the rows further
//   columns = ["pipeline.method", "pipeline.stacking"]   # grid axes
//   metric = "f_score"             # as for plots
//   baseline = "pipeline.stacking=off"   # optional: the cells of that column
//                                  # axis's other values count the sequences
//                                  # where they beat it
//   title = "f-score by preset"
// Without [[table]]: rows = "sequence", columns = every axis, f_score.
//
// Cells are ordered with the sequence outermost, then the axes in file
// order, the last axis varying fastest. A cell's key ("seq|axis=value|...")
// identifies it in the results store, so reruns skip finished cells.
// Errors name the file and line (aerostack::Error).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "aerostack/util/options.h"

namespace aerostack {

// One option assignment, "section.key" = value (text for SetFromText).
struct Assignment {
  std::string key;
  std::string value;
  bool operator==(const Assignment&) const = default;
};

struct SequenceSpec {
  enum class Kind { kSimulated, kFiles };
  std::string name;
  Kind kind = Kind::kSimulated;
  // kSimulated: "simulation.<key>" assignments (preset first, then the rest
  // of the table in file order).
  std::string preset;
  std::vector<Assignment> simulation;
  // kFiles:
  std::string input;
  std::string gt;
  bool one_based = false;
  // gsd = "auto": the GSD is estimated from the footage (gsd_estimate.h)
  // even when the experiment's base config gives one, as `aerostack detect
  // --gsd auto` does; without a GSD anywhere it is estimated anyway.
  bool estimate_gsd = false;
};

struct AxisValue {
  std::string label;  // shown in results and plots
  std::vector<Assignment> assignments;
  double x = std::numeric_limits<double>::quiet_NaN();  // plot position; NaN: categorical
  std::string group;                                    // compound values only; splits plot series
};

struct GridAxis {
  std::string name;  // "section.key" or the label of a compound axis
  std::vector<AxisValue> values;
};

struct Cell {
  int index = 0;  // position in the expansion order
  std::string key;
  int sequence = 0;  // index into Experiment::sequences
  std::string sequence_name;
  std::vector<int> value_index;         // per axis
  std::vector<std::string> labels;      // per axis
  std::vector<Assignment> assignments;  // fixed, then one or more per axis
};

struct PlotSpec {
  std::string x;                    // axis name
  std::vector<std::string> series;  // axis names (may be empty: one line)
  std::string metric = "f_score";
  std::string title;
};

struct TableSpec {
  std::vector<std::string> rows = {"sequence"};  // "preset", "sequence" or axis names
  std::vector<std::string> columns;              // axis names (may be empty: one column)
  std::string metric = "f_score";
  std::string baseline_axis;  // empty: no comparison
  std::string baseline_value;
  std::string title;
};

struct Experiment {
  std::string source;  // file name, for messages
  std::string output_dir;
  int threads = 0;
  std::string base_config;
  std::vector<Assignment> fixed;
  std::vector<SequenceSpec> sequences;
  std::vector<GridAxis> axes;
  std::vector<PlotSpec> plots;  // filled with the default if the file has none
  std::vector<TableSpec> tables;  // filled with the default if the file has none

  std::vector<std::string> AxisNames() const;
  int AxisIndex(const std::string& name) const;  // -1 if none
  std::vector<Cell> Cells() const;
};

Experiment ParseExperiment(const std::string& text, const std::string& name);
Experiment ReadExperiment(const std::string& path);

// Applies the fixed, sequence and every axis assignment to `sets` (option
// structs used as scratch), so unknown keys and bad values fail before any
// cell runs. Throws aerostack::Error naming the experiment file.
void ValidateExperiment(const Experiment& experiment, const std::vector<OptionSet*>& sets);

// The metric names a plot may use, and a result's value by name.
const std::vector<std::string>& MetricNames();

}  // namespace aerostack
