#include "aerostack/evaluation/results_store.h"

#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

namespace aerostack {
namespace {

const std::vector<std::string>& MetricColumns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c = MetricNames();
    c.push_back("seconds");
    return c;
  }();
  return columns;
}

void WriteAll(int fd, const std::string& text, const std::string& path) {
  // O_APPEND + one write per row: rows from several threads never interleave.
  const ssize_t n = ::write(fd, text.data(), text.size());
  if (n != static_cast<ssize_t>(text.size())) {
    throw Error(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
  }
  ::fsync(fd);
}

std::string Header(const std::vector<std::string>& axis_names) {
  std::vector<std::string> columns = {"cell", "sequence"};
  columns.insert(columns.end(), axis_names.begin(), axis_names.end());
  columns.insert(columns.end(), MetricColumns().begin(), MetricColumns().end());
  std::string header;
  for (const auto& c : columns) {
    if (!header.empty()) header += ',';
    header += CsvField(c);
  }
  return header + "\n";
}

struct ParsedResults {
  std::vector<StoredRow> rows;
  int lines = 0;      // complete lines, header included
  bool torn = false;  // the last line had no newline and was skipped
};

ParsedResults ParseResults(const std::string& text, const std::string& path,
                           const std::string& header, const std::vector<std::string>& axis_names) {
  ParsedResults out;
  const size_t num_columns = 2 + axis_names.size() + MetricColumns().size();
  size_t end_of_complete = text.size();
  if (!text.empty() && text.back() != '\n') {
    const size_t nl = text.find_last_of('\n');
    end_of_complete = nl == std::string::npos ? 0 : nl + 1;
    out.torn = true;
  }
  size_t start = 0;
  while (start < end_of_complete) {
    const size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    ++out.lines;
    if (out.lines == 1) {
      if (line + "\n" != header) {
        throw Error(fmt::format(
            "{}: written for other grid axes or metrics (header \"{}\", expected \"{}\"); move "
            "it away or use another output_dir",
            path, line, Trim(header)));
      }
      continue;
    }
    if (Trim(line).empty()) continue;
    const std::vector<std::string> f = SplitCsvLine(line);
    const std::string where = fmt::format("{}:{}", path, out.lines);
    if (f.size() != num_columns) {
      throw Error(fmt::format("{}: expected {} fields, got {}", where, num_columns, f.size()));
    }
    StoredRow row;
    row.cell = f[0];
    row.sequence = f[1];
    row.labels.assign(f.begin() + 2, f.begin() + 2 + axis_names.size());
    for (size_t i = 0; i < MetricColumns().size(); ++i) {
      row.metrics[MetricColumns()[i]] =
          ParseNumber(f[2 + axis_names.size() + i], where, MetricColumns()[i].c_str());
    }
    out.rows.push_back(std::move(row));
  }
  return out;
}

// Every detection in the scored frames: TPs, FPs and those excused by a
// do-not-care object.
double BoxesPerFrame(const EvaluationResult& r) {
  return r.frames > 0 ? static_cast<double>(r.tp + r.fp + r.dnc_excused) / r.frames : 0.0;
}

}  // namespace

std::vector<StoredRow> ReadResults(const std::string& path,
                                   const std::vector<std::string>& axis_names) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(path + ": no results file (run the experiment first)");
  }
  return ParseResults(ReadTextFile(path, "results file"), path, Header(axis_names), axis_names)
      .rows;
}

void PooledMetrics::Add(const StoredRow& row) {
  auto get = [&](const char* name) {
    const auto it = row.metrics.find(name);
    return it == row.metrics.end() ? 0.0 : it->second;
  };
  tp += get("tp");
  fp += get("fp");
  fn += get("fn");
  merged += get("merged");
  split += get("split");
  border_fp += get("border_fp");
  frames += get("frames");
  boxes += get("boxes_per_frame") * get("frames");
  n_modp_sum += get("n_modp");
  ++rows;
}

double PooledMetrics::Value(const std::string& metric) const {
  if (rows == 0) return std::numeric_limits<double>::quiet_NaN();
  const auto itp = static_cast<long long>(tp), ifp = static_cast<long long>(fp),
             ifn = static_cast<long long>(fn);
  if (metric == "tp") return tp;
  if (metric == "fp") return fp;
  if (metric == "fn") return fn;
  if (metric == "merged") return merged;
  if (metric == "split") return split;
  if (metric == "border_fp") return border_fp;
  if (metric == "frames") return frames;
  if (metric == "boxes_per_frame") return frames > 0 ? boxes / frames : 0.0;
  if (metric == "precision") return Precision(itp, ifp);
  if (metric == "recall") return Recall(itp, ifn);
  if (metric == "f_score") return FScore(Precision(itp, ifp), Recall(itp, ifn));
  if (metric == "n_moda") return NModa(itp, ifp, ifn);
  if (metric == "n_modp") return n_modp_sum / rows;
  throw Error("unknown metric \"" + metric + "\"");
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

ResultsStore::ResultsStore(std::string path, std::vector<std::string> axis_names)
    : path_(std::move(path)), axis_names_(std::move(axis_names)) {
  columns_ = {"cell", "sequence"};
  columns_.insert(columns_.end(), axis_names_.begin(), axis_names_.end());
  columns_.insert(columns_.end(), MetricColumns().begin(), MetricColumns().end());
  const std::string header = Header(axis_names_);

  std::error_code ec;
  if (std::filesystem::exists(path_, ec)) {
    std::string text = ReadTextFile(path_, "results file");
    ParsedResults parsed = ParseResults(text, path_, header, axis_names_);
    rows_ = std::move(parsed.rows);
    for (const StoredRow& row : rows_) done_.insert(row.cell);
    if (parsed.torn) {
      LogWarning("{}: dropped an incomplete last row (interrupted run)", path_);
      text.erase(text.find_last_of('\n') == std::string::npos ? 0 : text.find_last_of('\n') + 1);
    }
    if (parsed.lines == 0) text = header;
    if (parsed.torn || parsed.lines == 0) WriteFileAtomically(path_, text);
  } else {
    WriteFileAtomically(path_, header);
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0)
    throw Error(fmt::format("{}: cannot open for appending: {}", path_, std::strerror(errno)));
}

ResultsStore::~ResultsStore() {
  if (fd_ >= 0) ::close(fd_);
}

bool ResultsStore::Has(const std::string& cell_key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_.count(cell_key) != 0;
}

void ResultsStore::Append(const Cell& cell, const EvaluationResult& r, double seconds) {
  AEROSTACK_CHECK(cell.labels.size() == axis_names_.size());
  StoredRow row;
  row.cell = cell.key;
  row.sequence = cell.sequence_name;
  row.labels = cell.labels;
  row.metrics = {{"tp", static_cast<double>(r.tp)},
                 {"fp", static_cast<double>(r.fp)},
                 {"fn", static_cast<double>(r.fn)},
                 {"precision", r.precision},
                 {"recall", r.recall},
                 {"f_score", r.f_score},
                 {"n_moda", r.n_moda},
                 {"n_modp", r.n_modp},
                 {"merged", static_cast<double>(r.merged)},
                 {"split", static_cast<double>(r.split)},
                 {"border_fp", static_cast<double>(r.border_fp)},
                 {"frames", static_cast<double>(r.frames)},
                 {"boxes_per_frame", BoxesPerFrame(r)},
                 {"seconds", seconds}};
  std::string line = CsvField(row.cell) + "," + CsvField(row.sequence);
  for (const auto& l : row.labels) {
    line += ',';
    line += CsvField(l);
  }
  line += fmt::format(",{},{},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{},{},{},{:.6f},{:.3f}\n",
                      r.tp, r.fp, r.fn, r.precision, r.recall, r.f_score, r.n_moda, r.n_modp,
                      r.merged, r.split, r.border_fp, r.frames, BoxesPerFrame(r), seconds);
  std::lock_guard<std::mutex> lock(mutex_);
  WriteAll(fd_, line, path_);
  done_.insert(row.cell);
  rows_.push_back(std::move(row));
}

std::vector<StoredRow> ResultsStore::Rows() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rows_;
}

}  // namespace aerostack
