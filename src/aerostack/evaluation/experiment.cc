#include "aerostack/evaluation/experiment.h"

#include <fmt/core.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "aerostack/io/config.h"
#include "aerostack/io/toml_util.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

std::string Where(const std::string& name, const toml::node& node) {
  return TomlLocation(name, node);
}

// A scalar as text for OptionSet::SetFromText; throws for arrays/tables.
std::string ScalarText(const toml::node& node, const std::string& where, const std::string& key) {
  if (auto v = node.as_integer()) return fmt::format("{}", v->get());
  if (auto v = node.as_floating_point()) return fmt::format("{}", v->get());
  if (auto v = node.as_boolean()) return v->get() ? "true" : "false";
  if (auto v = node.as_string()) return v->get();
  throw Error(fmt::format("{}: {} must be a number, boolean or string", where, key));
}

double NumericOrNan(const toml::node& node) {
  if (auto v = node.as_integer()) return static_cast<double>(v->get());
  if (auto v = node.as_floating_point()) return v->get();
  return std::numeric_limits<double>::quiet_NaN();
}

struct Leaf {
  std::string key;
  const toml::node* node;
};

bool SourceLess(const Leaf& a, const Leaf& b) {
  const auto& pa = a.node->source().begin;
  const auto& pb = b.node->source().begin;
  return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
}

// Flattens nested tables ("stacking.h_min" written as a dotted key) into
// leaves in file order. Arrays are leaves.
void Flatten(const toml::table& table, const std::string& prefix, std::vector<Leaf>* out) {
  for (const auto& [k, node] : table) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = node.as_table()) {
      Flatten(*sub, key, out);
    } else {
      out->push_back({key, &node});
    }
  }
}

std::vector<Leaf> FlattenSorted(const toml::table& table) {
  std::vector<Leaf> leaves;
  Flatten(table, "", &leaves);
  std::stable_sort(leaves.begin(), leaves.end(), SourceLess);
  return leaves;
}

void RequireOptionKey(const std::string& key, const std::string& where) {
  const size_t dot = key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == key.size()) {
    throw Error(fmt::format("{}: \"{}\" is not an option key (expected section.key)", where, key));
  }
}

std::string RequireString(const toml::table& t, const char* key, const std::string& where) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return "";
  if (!n->is_string()) throw Error(fmt::format("{}: {} must be a string", Where(where, *n), key));
  return n->as_string()->get();
}

SequenceSpec ParseSequence(const toml::table& t, const std::string& name) {
  SequenceSpec s;
  const std::string where = Where(name, t);
  s.name = RequireString(t, "name", name);
  const bool files = t.contains("input") || t.contains("gt");
  if (files) {
    s.kind = SequenceSpec::Kind::kFiles;
    s.input = RequireString(t, "input", name);
    s.gt = RequireString(t, "gt", name);
    if (s.input.empty() || s.gt.empty()) {
      throw Error(where + ": a file sequence needs both input and gt");
    }
    for (const auto& [k, node] : t) {
      const std::string key(k.str());
      if (key == "name" || key == "input" || key == "gt") continue;
      if (key == "one_based" && node.is_boolean()) {
        s.one_based = node.as_boolean()->get();
        continue;
      }
      if (key == "gsd" && node.is_string() && node.as_string()->get() == "auto") {
        s.estimate_gsd = true;
        continue;
      }
      throw Error(
          fmt::format("{}: unknown key \"{}\" in a file sequence (name, input, gt, "
                      "one_based, gsd = \"auto\")",
                      Where(name, node), key));
    }
    if (s.name.empty()) s.name = Trim(s.input.substr(s.input.find_last_of('/') + 1));
  } else {
    s.kind = SequenceSpec::Kind::kSimulated;
    s.preset = RequireString(t, "preset", name);
    if (s.preset.empty()) throw Error(where + ": a sequence needs preset, or input and gt");
    for (const Leaf& leaf : FlattenSorted(t)) {
      if (leaf.key == "name") continue;
      const std::string at = Where(name, *leaf.node);
      s.simulation.push_back({"simulation." + leaf.key, ScalarText(*leaf.node, at, leaf.key)});
    }
    std::stable_partition(s.simulation.begin(), s.simulation.end(),
                          [](const Assignment& a) { return a.key == "simulation.preset"; });
    if (s.name.empty()) {
      std::string seed = "1";
      for (const auto& a : s.simulation)
        if (a.key == "simulation.seed") seed = a.value;
      s.name = s.preset + "-" + seed;
    }
  }
  return s;
}

GridAxis ParseAxis(const Leaf& leaf, const std::string& name) {
  GridAxis axis;
  axis.name = leaf.key;
  const std::string where = Where(name, *leaf.node);
  const toml::array* values = leaf.node->as_array();
  if (values == nullptr) {
    throw Error(fmt::format("{}: grid axis {} must be an array of values", where, leaf.key));
  }
  if (values->empty()) throw Error(fmt::format("{}: grid axis {} has no values", where, leaf.key));
  std::set<std::string> labels;
  for (const toml::node& v : *values) {
    const std::string at = Where(name, v);
    AxisValue value;
    if (const toml::table* t = v.as_table()) {
      for (const Leaf& item : FlattenSorted(*t)) {
        const std::string item_at = Where(name, *item.node);
        if (item.key == "name") {
          value.label = ScalarText(*item.node, item_at, "name");
        } else if (item.key == "group") {
          value.group = ScalarText(*item.node, item_at, "group");
        } else if (item.key == "x") {
          value.x = NumericOrNan(*item.node);
          if (!std::isfinite(value.x)) throw Error(item_at + ": x must be a finite number");
        } else {
          RequireOptionKey(item.key, item_at);
          value.assignments.push_back({item.key, ScalarText(*item.node, item_at, item.key)});
        }
      }
      if (value.assignments.empty()) {
        throw Error(fmt::format("{}: a value of grid axis {} assigns no option", at, leaf.key));
      }
      if (value.label.empty()) {
        for (const auto& a : value.assignments)
          value.label += (value.label.empty() ? "" : " ") + a.key + "=" + a.value;
      }
    } else {
      RequireOptionKey(leaf.key, at);
      value.label = ScalarText(v, at, leaf.key);
      value.assignments.push_back({leaf.key, value.label});
      value.x = NumericOrNan(v);
    }
    if (value.label.find_first_of("|\n\"") != std::string::npos) {
      throw Error(fmt::format("{}: value label \"{}\" may not hold | or quotes", at, value.label));
    }
    if (!labels.insert(value.label).second) {
      throw Error(fmt::format("{}: grid axis {} lists \"{}\" twice", at, leaf.key, value.label));
    }
    axis.values.push_back(std::move(value));
  }
  return axis;
}

std::vector<std::string> StringOrArray(const toml::node& node, const std::string& where,
                                       const char* key) {
  std::vector<std::string> out;
  if (node.is_string()) {
    out.push_back(node.as_string()->get());
  } else if (const toml::array* a = node.as_array()) {
    for (const auto& e : *a) {
      if (!e.is_string()) throw Error(fmt::format("{}: {} must hold strings", where, key));
      out.push_back(e.as_string()->get());
    }
  } else {
    throw Error(fmt::format("{}: {} must be a string or an array of strings", where, key));
  }
  return out;
}

PlotSpec ParsePlot(const toml::table& t, const std::string& name, const Experiment& e) {
  PlotSpec p;
  const std::string where = Where(name, t);
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    const std::string at = Where(name, node);
    if (key == "x") {
      p.x = RequireString(t, "x", name);
    } else if (key == "series") {
      p.series = StringOrArray(node, at, "series");
    } else if (key == "metric") {
      p.metric = RequireString(t, "metric", name);
    } else if (key == "title") {
      p.title = RequireString(t, "title", name);
    } else {
      throw Error(fmt::format("{}: unknown plot key \"{}\" (x, series, metric, title)", at, key));
    }
  }
  if (p.x.empty()) throw Error(where + ": a plot needs x = \"<grid axis>\"");
  for (const std::string& axis : std::vector<std::string>{p.x}) {
    if (e.AxisIndex(axis) < 0)
      throw Error(fmt::format("{}: plot x \"{}\" is no grid axis", where, axis));
  }
  for (const std::string& axis : p.series) {
    if (e.AxisIndex(axis) < 0) {
      throw Error(fmt::format("{}: plot series \"{}\" is no grid axis", where, axis));
    }
    if (axis == p.x) throw Error(fmt::format("{}: plot series \"{}\" is also x", where, axis));
  }
  const auto& metrics = MetricNames();
  if (std::find(metrics.begin(), metrics.end(), p.metric) == metrics.end()) {
    throw Error(fmt::format("{}: unknown plot metric \"{}\"", where, p.metric));
  }
  return p;
}

TableSpec ParseTable(const toml::table& t, const std::string& name, const Experiment& e) {
  TableSpec spec;
  const std::string where = Where(name, t);
  bool columns_given = false;
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    const std::string at = Where(name, node);
    if (key == "rows") {
      spec.rows = StringOrArray(node, at, "rows");
    } else if (key == "columns") {
      spec.columns = StringOrArray(node, at, "columns");
      columns_given = true;
    } else if (key == "metric") {
      spec.metric = RequireString(t, "metric", name);
    } else if (key == "baseline") {
      const std::string text = RequireString(t, "baseline", name);
      const size_t eq = text.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
        throw Error(
            fmt::format("{}: baseline \"{}\": expected \"<column axis>=<value>\"", at, text));
      }
      spec.baseline_axis = text.substr(0, eq);
      spec.baseline_value = text.substr(eq + 1);
    } else if (key == "title") {
      spec.title = RequireString(t, "title", name);
    } else {
      throw Error(fmt::format(
          "{}: unknown table key \"{}\" (rows, columns, metric, baseline, title)", at, key));
    }
  }
  if (!columns_given) spec.columns = e.AxisNames();
  std::set<std::string> used;
  for (const std::string& r : spec.rows) {
    if (r != "preset" && r != "sequence" && e.AxisIndex(r) < 0) {
      throw Error(fmt::format("{}: table row \"{}\" is neither preset, sequence nor a grid axis",
                              where, r));
    }
    if (!used.insert(r).second) throw Error(fmt::format("{}: table row \"{}\" twice", where, r));
  }
  if (spec.rows.empty()) throw Error(where + ": a table needs at least one row key");
  for (const std::string& c : spec.columns) {
    if (e.AxisIndex(c) < 0) {
      throw Error(fmt::format("{}: table column \"{}\" is no grid axis", where, c));
    }
    if (!used.insert(c).second) {
      throw Error(fmt::format("{}: table column \"{}\" is also a row or listed twice", where, c));
    }
  }
  const auto& metrics = MetricNames();
  if (std::find(metrics.begin(), metrics.end(), spec.metric) == metrics.end()) {
    throw Error(fmt::format("{}: unknown table metric \"{}\"", where, spec.metric));
  }
  if (!spec.baseline_axis.empty()) {
    if (std::find(spec.columns.begin(), spec.columns.end(), spec.baseline_axis) ==
        spec.columns.end()) {
      throw Error(
          fmt::format("{}: baseline axis \"{}\" is no table column", where, spec.baseline_axis));
    }
    const GridAxis& axis = e.axes[e.AxisIndex(spec.baseline_axis)];
    if (std::none_of(axis.values.begin(), axis.values.end(),
                     [&](const AxisValue& v) { return v.label == spec.baseline_value; })) {
      throw Error(fmt::format("{}: baseline value \"{}\" is no value of {}", where,
                              spec.baseline_value, spec.baseline_axis));
    }
  }
  return spec;
}

}  // namespace

const std::vector<std::string>& MetricNames() {
  static const std::vector<std::string> names = {
      "tp",     "fp",    "fn",        "precision", "recall", "f_score",        "n_moda",
      "n_modp", "merged", "split", "border_fp", "frames", "boxes_per_frame"};
  return names;
}

std::vector<std::string> Experiment::AxisNames() const {
  std::vector<std::string> names;
  for (const auto& a : axes) names.push_back(a.name);
  return names;
}

int Experiment::AxisIndex(const std::string& name) const {
  for (size_t i = 0; i < axes.size(); ++i)
    if (axes[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<Cell> Experiment::Cells() const {
  std::vector<Cell> cells;
  for (size_t s = 0; s < sequences.size(); ++s) {
    std::vector<int> idx(axes.size(), 0);
    while (true) {
      Cell c;
      c.index = static_cast<int>(cells.size());
      c.sequence = static_cast<int>(s);
      c.sequence_name = sequences[s].name;
      c.value_index = idx;
      c.assignments = fixed;
      c.key = sequences[s].name;
      for (size_t a = 0; a < axes.size(); ++a) {
        const AxisValue& v = axes[a].values[idx[a]];
        c.labels.push_back(v.label);
        c.assignments.insert(c.assignments.end(), v.assignments.begin(), v.assignments.end());
        c.key += "|" + axes[a].name + "=" + v.label;
      }
      cells.push_back(std::move(c));
      int a = static_cast<int>(axes.size()) - 1;
      while (a >= 0 && ++idx[a] == static_cast<int>(axes[a].values.size())) idx[a--] = 0;
      if (a < 0) break;
    }
  }
  return cells;
}

Experiment ParseExperiment(const std::string& text, const std::string& name) {
  const toml::table root = ParseToml(text, name);
  Experiment e;
  e.source = name;
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    const std::string at = Where(name, node);
    if (key == "output_dir") {
      e.output_dir = RequireString(root, "output_dir", name);
    } else if (key == "base_config") {
      e.base_config = RequireString(root, "base_config", name);
    } else if (key == "threads") {
      if (!node.is_integer() || node.as_integer()->get() < 0 || node.as_integer()->get() > 1024) {
        throw Error(at + ": threads must be an integer in [0, 1024]");
      }
      e.threads = static_cast<int>(node.as_integer()->get());
    } else if (key == "fixed") {
      if (!node.is_table()) throw Error(at + ": fixed must be a table");
      for (const Leaf& leaf : FlattenSorted(*node.as_table())) {
        const std::string leaf_at = Where(name, *leaf.node);
        RequireOptionKey(leaf.key, leaf_at);
        e.fixed.push_back({leaf.key, ScalarText(*leaf.node, leaf_at, leaf.key)});
      }
    } else if (key == "sequence") {
      const toml::array* a = node.as_array();
      if (a == nullptr || !a->is_array_of_tables()) {
        throw Error(at + ": sequences are written as [[sequence]] tables");
      }
      for (const auto& t : *a) e.sequences.push_back(ParseSequence(*t.as_table(), name));
    } else if (key == "grid") {
      if (!node.is_table()) throw Error(at + ": grid must be a table");
      for (const Leaf& leaf : FlattenSorted(*node.as_table()))
        e.axes.push_back(ParseAxis(leaf, name));
    } else if (key != "plot" && key != "table") {
      throw Error(
          fmt::format("{}: unknown key \"{}\" (output_dir, threads, base_config, fixed, "
                      "sequence, grid, plot, table)",
                      at, key));
    }
  }
  if (e.output_dir.empty()) throw Error(name + ": output_dir is required");
  if (e.sequences.empty()) throw Error(name + ": at least one [[sequence]] is required");
  std::set<std::string> names;
  for (const auto& s : e.sequences) {
    if (s.name.find_first_of("|\n\"") != std::string::npos) {
      throw Error(fmt::format("{}: sequence name \"{}\" may not hold | or quotes", name, s.name));
    }
    if (!names.insert(s.name).second) {
      throw Error(fmt::format("{}: two sequences are named \"{}\"", name, s.name));
    }
  }
  if (const toml::node* plots = root.get("plot")) {
    const toml::array* a = plots->as_array();
    if (a == nullptr || !a->is_array_of_tables()) {
      throw Error(Where(name, *plots) + ": plots are written as [[plot]] tables");
    }
    for (const auto& t : *a) e.plots.push_back(ParsePlot(*t.as_table(), name, e));
  } else if (!e.axes.empty()) {
    PlotSpec p;
    p.x = e.axes[0].name;
    if (e.axes.size() > 1) p.series = {e.axes[1].name};
    e.plots.push_back(p);
  }
  if (const toml::node* tables = root.get("table")) {
    const toml::array* a = tables->as_array();
    if (a == nullptr || !a->is_array_of_tables()) {
      throw Error(Where(name, *tables) + ": tables are written as [[table]] tables");
    }
    for (const auto& t : *a) e.tables.push_back(ParseTable(*t.as_table(), name, e));
  } else {
    TableSpec t;
    t.columns = e.AxisNames();
    e.tables.push_back(t);
  }
  return e;
}

Experiment ReadExperiment(const std::string& path) {
  return ParseExperiment(ReadTextFile(path, "experiment file"), path);
}

void ValidateExperiment(const Experiment& experiment, const std::vector<OptionSet*>& sets) {
  auto apply = [&](const Assignment& a, const std::string& context) {
    try {
      ApplyAssignment(a.key + "=" + a.value, sets);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}: {}", experiment.source, context, e.what()));
    }
  };
  for (const auto& a : experiment.fixed) apply(a, "[fixed]");
  for (const auto& s : experiment.sequences)
    for (const auto& a : s.simulation) apply(a, "sequence " + s.name);
  for (const auto& axis : experiment.axes)
    for (const auto& v : axis.values)
      for (const auto& a : v.assignments) apply(a, "grid " + axis.name + " = " + v.label);
}

}  // namespace aerostack
