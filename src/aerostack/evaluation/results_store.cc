#include "aerostack/evaluation/results_store.h"

#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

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

}  // namespace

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
  std::string header;
  for (const auto& c : columns_) {
    if (!header.empty()) header += ',';
    header += CsvField(c);
  }
  header += "\n";

  std::error_code ec;
  if (std::filesystem::exists(path_, ec)) {
    std::string text = ReadTextFile(path_, "results file");
    bool torn = false;
    if (!text.empty() && text.back() != '\n') {
      text.erase(text.find_last_of('\n') == std::string::npos ? 0 : text.find_last_of('\n') + 1);
      torn = true;
    }
    size_t start = 0;
    int line_no = 0;
    while (start < text.size()) {
      const size_t end = text.find('\n', start);
      const std::string line = text.substr(start, end - start);
      start = end + 1;
      ++line_no;
      if (line_no == 1) {
        if (line + "\n" != header) {
          throw Error(fmt::format(
              "{}: written for other grid axes (header \"{}\", expected \"{}\"); move it away or "
              "use another output_dir",
              path_, line, Trim(header)));
        }
        continue;
      }
      if (Trim(line).empty()) continue;
      const std::vector<std::string> f = SplitCsvLine(line);
      const std::string where = fmt::format("{}:{}", path_, line_no);
      if (f.size() != columns_.size()) {
        throw Error(
            fmt::format("{}: expected {} fields, got {}", where, columns_.size(), f.size()));
      }
      StoredRow row;
      row.cell = f[0];
      row.sequence = f[1];
      row.labels.assign(f.begin() + 2, f.begin() + 2 + axis_names_.size());
      for (size_t i = 0; i < MetricColumns().size(); ++i) {
        row.metrics[MetricColumns()[i]] =
            ParseNumber(f[2 + axis_names_.size() + i], where, MetricColumns()[i].c_str());
      }
      done_.insert(row.cell);
      rows_.push_back(std::move(row));
    }
    if (line_no == 0) text = header;
    if (torn || line_no == 0) {
      if (torn) LogWarning("{}: dropped an incomplete last row (interrupted run)", path_);
      WriteFileAtomically(path_, text);
    }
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
                 {"seconds", seconds}};
  std::string line = CsvField(row.cell) + "," + CsvField(row.sequence);
  for (const auto& l : row.labels) {
    line += ',';
    line += CsvField(l);
  }
  line += fmt::format(",{},{},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{:.3f}\n", r.tp, r.fp,
                      r.fn, r.precision, r.recall, r.f_score, r.n_moda, r.n_modp, r.merged, seconds);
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
