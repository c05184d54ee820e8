#include "aerostack/evaluation/plot.h"

#include <fmt/core.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

// A double-quoted gnuplot string; `text` also escapes the characters that
// gnuplot's enhanced text mode would interpret (for titles and labels, not
// file names).
std::string GnuplotString(const std::string& s, bool text = true) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (text &&
        (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~')) {
      out += "\\\\";
    }
    out += c;
  }
  return out + "\"";
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string FileSafe(const std::string& s) {
  std::string out;
  for (char c : s)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  return out;
}

}  // namespace

std::optional<std::string> FindGnuplot() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::string dirs = path;
  size_t start = 0;
  while (start <= dirs.size()) {
    size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    const std::string dir = dirs.substr(start, end - start);
    start = end + 1;
    if (dir.empty()) continue;
    const std::string candidate = dir + "/gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

PlotOutcome WritePlot(const PlotFigure& figure, const std::string& base_path) {
  PlotOutcome out;
  out.data_path = base_path + ".dat";
  out.script_path = base_path + ".gp";
  out.png_path = base_path + ".png";
  // One gnuplot data block per series (separated by two blank lines).
  std::string data = fmt::format("# {}\n# x\t{}\tx_label\n", figure.title, figure.y_label);
  for (const PlotSeries& s : figure.series) {
    data += fmt::format("# series: {}\n", s.name);
    for (const PlotPoint& p : s.points)
      data += fmt::format("{}\t{}\t\"{}\"\n", p.x, p.y, p.x_label);
    data += "\n\n";
  }
  WriteFileAtomically(out.data_path, data);

  const std::string data_name = std::filesystem::path(out.data_path).filename().string();
  const std::string png_name = std::filesystem::path(out.png_path).filename().string();
  std::string gp;
  gp += "# Made by aerostack; run in this folder: gnuplot " +
        std::filesystem::path(out.script_path).filename().string() + "\n";
  gp += "set terminal pngcairo size 900,560 enhanced font 'Sans,11'\n";
  gp += "set output " + GnuplotString(png_name, false) + "\n";
  gp += "set title " + GnuplotString(figure.title) + "\n";
  gp += "set xlabel " + GnuplotString(figure.x_label) + "\n";
  gp += "set ylabel " + GnuplotString(figure.y_label) + "\n";
  gp += "set grid\nset key outside right top box\nset datafile separator '\\t'\n";
  gp += "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n";
  if (figure.categorical_x) gp += "set xtics rotate by -30\n";
  if (figure.log_x && !figure.categorical_x) gp += "set logscale x\nset autoscale xfix\n";
  const char* styles[] = {"pt 7 lc rgb '#1f77b4'",  "pt 5 lc rgb '#d62728'",
                          "pt 9 lc rgb '#2ca02c'",  "pt 11 lc rgb '#9467bd'",
                          "pt 13 lc rgb '#ff7f0e'", "pt 4 lc rgb '#8c564b'"};
  std::string plot = "plot ";
  for (size_t i = 0; i < figure.series.size(); ++i) {
    if (i > 0) plot += ", \\\n     ";
    plot += fmt::format("{} index {} using 1:2{} with linespoints lw 2 ps 1.3 {} title {}",
                        GnuplotString(data_name, false), i, figure.categorical_x ? ":xtic(3)" : "",
                        styles[i % 6], GnuplotString(figure.series[i].name));
  }
  if (figure.series.empty()) plot = "plot 1/0 notitle";
  gp += plot + "\n";
  WriteFileAtomically(out.script_path, gp);

  const std::optional<std::string> gnuplot = FindGnuplot();
  if (!gnuplot) {
    out.message = "gnuplot not found on PATH: wrote " + out.script_path +
                  " and its data but no PNG (install gnuplot-nox and run it there)";
    return out;
  }
  std::error_code ec;
  std::filesystem::remove(out.png_path, ec);
  const std::filesystem::path dir = std::filesystem::path(out.script_path).parent_path();
  const std::string cmd =
      "cd " + ShellQuote(dir.empty() ? "." : dir.string()) + " && " + ShellQuote(*gnuplot) + " " +
      ShellQuote(std::filesystem::path(out.script_path).filename().string()) + " 2>&1";
  std::string log;
  if (FILE* pipe = ::popen(cmd.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, pipe) != nullptr) log += buf;
    const int status = ::pclose(pipe);
    out.png_written = WIFEXITED(status) && WEXITSTATUS(status) == 0 &&
                      std::filesystem::file_size(out.png_path, ec) > 0 && !ec;
  }
  if (!out.png_written) {
    const size_t nl = log.find('\n');
    out.message = "gnuplot failed on " + out.script_path + ": " +
                  (log.empty() ? std::string("no output") : Trim(log.substr(0, nl)));
  }
  return out;
}

std::vector<PlotFigure> FiguresFromRows(const Experiment& experiment, const PlotSpec& spec,
                                        const std::vector<StoredRow>& rows) {
  const int x_axis = experiment.AxisIndex(spec.x);
  AEROSTACK_CHECK(x_axis >= 0);
  std::vector<int> series_axes;
  for (const auto& s : spec.series) series_axes.push_back(experiment.AxisIndex(s));
  std::vector<int> rest;
  for (int a = 0; a < static_cast<int>(experiment.axes.size()); ++a) {
    if (a != x_axis && std::find(series_axes.begin(), series_axes.end(), a) == series_axes.end())
      rest.push_back(a);
  }
  const GridAxis& xa = experiment.axes[x_axis];
  const bool categorical = std::any_of(xa.values.begin(), xa.values.end(),
                                       [](const AxisValue& v) { return std::isnan(v.x); });
  double x_min = std::numeric_limits<double>::infinity(), x_max = 0;
  for (const AxisValue& v : xa.values) {
    x_min = std::min(x_min, v.x);
    x_max = std::max(x_max, v.x);
  }
  const bool log_x = !categorical && x_min > 0 && x_max >= 20 * x_min;
  auto value_of = [](const GridAxis& axis, const std::string& label) -> const AxisValue* {
    for (const auto& v : axis.values)
      if (v.label == label) return &v;
    return nullptr;
  };

  // figure key -> series name -> x index -> sums
  std::map<std::string, std::map<std::string, std::map<int, PooledMetrics>>> groups;
  std::map<std::string, std::string> figure_title_part;
  std::vector<std::string> figure_order;
  const bool pooled = experiment.sequences.size() > 1;
  for (const StoredRow& row : rows) {
    if (row.labels.size() != experiment.axes.size()) continue;
    const AxisValue* xv = value_of(xa, row.labels[x_axis]);
    if (xv == nullptr) continue;  // a row of an older grid
    const int xi = static_cast<int>(xv - xa.values.data());
    std::string series;
    for (int a : series_axes) series += (series.empty() ? "" : " ") + row.labels[a];
    if (!xv->group.empty()) series += (series.empty() ? "" : " ") + xv->group;
    if (series.empty()) series = spec.metric;
    std::string rest_part;
    for (int a : rest)
      rest_part += (rest_part.empty() ? "" : ", ") + experiment.axes[a].name + "=" + row.labels[a];
    std::vector<std::string> keys = {row.sequence};
    if (pooled) keys.push_back("all sequences");
    for (const std::string& seq : keys) {
      const std::string key = seq + (rest_part.empty() ? "" : " (" + rest_part + ")");
      if (!figure_title_part.count(key)) {
        figure_title_part[key] = key;
        figure_order.push_back(key);
      }
      groups[key][series][xi].Add(row);
    }
  }
  std::stable_partition(figure_order.begin(), figure_order.end(),
                        [](const std::string& k) { return k.rfind("all sequences", 0) != 0; });
  std::vector<PlotFigure> figures;
  for (const std::string& key : figure_order) {
    PlotFigure f;
    f.name = FileSafe(spec.metric + "_vs_" + spec.x + "_" + key);
    f.title = (spec.title.empty() ? spec.metric + " vs " + spec.x : spec.title) + ": " + key;
    f.x_label = spec.x;
    f.y_label = spec.metric;
    f.categorical_x = categorical;
    f.log_x = log_x;
    for (const auto& [name, points] : groups[key]) {
      PlotSeries s;
      s.name = name;
      for (const auto& [xi, sum] : points) {
        PlotPoint p;
        p.x = categorical ? xi : xa.values[xi].x;
        p.x_label = xa.values[xi].label;
        p.y = sum.Value(spec.metric);
        s.points.push_back(p);
      }
      std::sort(s.points.begin(), s.points.end(),
                [](const PlotPoint& a, const PlotPoint& b) { return a.x < b.x; });
      f.series.push_back(std::move(s));
    }
    // Series in the order of their axis values, not alphabetical.
    if (series_axes.size() == 1) {
      const GridAxis& sa = experiment.axes[series_axes[0]];
      auto rank = [&](const std::string& name) {
        for (size_t i = 0; i < sa.values.size(); ++i)
          if (name.rfind(sa.values[i].label, 0) == 0) return static_cast<int>(i);
        return static_cast<int>(sa.values.size());
      };
      std::stable_sort(
          f.series.begin(), f.series.end(),
          [&](const PlotSeries& a, const PlotSeries& b) { return rank(a.name) < rank(b.name); });
    }
    figures.push_back(std::move(f));
  }
  return figures;
}

}  // namespace aerostack
