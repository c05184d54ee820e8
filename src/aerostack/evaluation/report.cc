#include "aerostack/evaluation/report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <functional>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"

namespace aerostack {

std::string FormatResultTable(const std::vector<ResultColumn>& columns) {
  const ModpConvention convention =
      columns.empty() ? ModpConvention::kF4de : columns.front().result.modp_convention;
  const ModpConvention other =
      convention == ModpConvention::kF4de ? ModpConvention::kClear : ModpConvention::kF4de;
  struct Row {
    std::string label;
    std::function<std::string(const EvaluationResult&)> value;
  };
  auto count = [](long long EvaluationResult::*field) {
    return [field](const EvaluationResult& r) { return fmt::format("{}", r.*field); };
  };
  auto ratio = [](double EvaluationResult::*field) {
    return [field](const EvaluationResult& r) { return fmt::format("{:.3f}", r.*field); };
  };
  const std::vector<Row> rows = {
      {"TP", count(&EvaluationResult::tp)},
      {"FP", count(&EvaluationResult::fp)},
      {"FN", count(&EvaluationResult::fn)},
      {"Precision", ratio(&EvaluationResult::precision)},
      {"Recall", ratio(&EvaluationResult::recall)},
      {"f-score", ratio(&EvaluationResult::f_score)},
      {"N-MODA", ratio(&EvaluationResult::n_moda)},
      {fmt::format("N-MODP ({})", ToString(convention)), ratio(&EvaluationResult::n_modp)},
      {fmt::format("N-MODP ({})", ToString(other)),
       ratio(other == ModpConvention::kClear ? &EvaluationResult::n_modp_clear
                                             : &EvaluationResult::n_modp_f4de)},
      {"frames", count(&EvaluationResult::frames)},
      {"DNC-excused", count(&EvaluationResult::dnc_excused)},
      {"merged", count(&EvaluationResult::merged)},
      {"split", count(&EvaluationResult::split)},
  };
  size_t label_width = 7;  // "Measure"
  for (const Row& r : rows) label_width = std::max(label_width, r.label.size());
  std::vector<size_t> widths;
  for (const ResultColumn& c : columns) {
    size_t w = std::max<size_t>(c.name.size(), 6);
    for (const Row& r : rows) w = std::max(w, r.value(c.result).size());
    widths.push_back(w);
  }
  std::string out = fmt::format("{:<{}}", "Measure", label_width);
  for (size_t i = 0; i < columns.size(); ++i)
    out += fmt::format("  {:>{}}", columns[i].name, widths[i]);
  out += "\n";
  for (const Row& r : rows) {
    out += fmt::format("{:<{}}", r.label, label_width);
    for (size_t i = 0; i < columns.size(); ++i)
      out += fmt::format("  {:>{}}", r.value(columns[i].result), widths[i]);
    out += "\n";
  }
  return out;
}

nlohmann::json ResultToJson(const EvaluationResult& r) {
  return {{"tp", r.tp},
          {"fp", r.fp},
          {"fn", r.fn},
          {"precision", r.precision},
          {"recall", r.recall},
          {"f_score", r.f_score},
          {"n_moda", r.n_moda},
          {"n_modp", r.n_modp},
          {"n_modp_convention", std::string(ToString(r.modp_convention))},
          {"n_modp_f4de", r.n_modp_f4de},
          {"n_modp_clear", r.n_modp_clear},
          {"dnc_excused", r.dnc_excused},
          {"merged", r.merged},
          {"split", r.split},
          {"border_fp", r.border_fp},
          {"frames", r.frames},
          {"frames_with_matches", r.frames_with_matches}};
}

namespace {

int ParseFrame(const std::string& text, const std::string& flag, const std::string& whole) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || v < 0 ||
      v > 1000000000L) {
    throw Error(fmt::format("{} \"{}\": expected A:B with frame numbers >= 0", flag, whole));
  }
  return static_cast<int>(v);
}

}  // namespace

void ParseFrameRange(const std::string& text, const std::string& flag, EvaluationOptions* options) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos) {
    throw Error(fmt::format("{} \"{}\": expected A:B, A: or :B", flag, text));
  }
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  if (a.empty() && b.empty()) throw Error(fmt::format("{} \"{}\": expected A:B", flag, text));
  options->first_frame = a.empty() ? 0 : ParseFrame(a, flag, text);
  options->last_frame = b.empty() ? -1 : ParseFrame(b, flag, text);
  if (options->last_frame >= 0 && options->last_frame < options->first_frame) {
    throw Error(fmt::format("{} \"{}\": the last frame is before the first", flag, text));
  }
}

std::set<ObjectClass> ParseClassList(const std::string& text, const std::string& flag) {
  std::set<ObjectClass> out;
  if (Trim(text).empty() || Trim(text) == "none") return out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    const std::string name = Trim(std::string_view(text).substr(start, end - start));
    ObjectClass c{};
    if (!FromString(name, &c)) {
      throw Error(
          fmt::format("{} \"{}\": unknown class \"{}\" (car, van, truck, bus, motorcycle, bicycle, "
                      "pedestrian, unknown or 0-7)",
                      flag, text, name));
    }
    out.insert(c);
    start = end + 1;
  }
  return out;
}

}  // namespace aerostack
