// Text and JSON reports of evaluation results: the Table-2-style table of
// `aerostack eval` (one column per detection file, e.g. without / with
// stacking side by side), its JSON form, and the --frames A:B syntax.
#pragma once

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"

namespace aerostack {

struct ResultColumn {
  std::string name;  // column header (e.g. the detection file's stem)
  EvaluationResult result;
};

// Rows: TP, FP, FN, Precision, Recall, f-score, N-MODA, N-MODP (in the
// result's convention, named), the other N-MODP convention, frames,
// excused detections and merged detections (metrics.h). Ratios with 3
// decimals as in the paper.
std::string FormatResultTable(const std::vector<ResultColumn>& columns);

// {"tp":..,"fp":..,"fn":..,"precision":..,"recall":..,"f_score":..,
//  "n_moda":..,"n_modp":..,"n_modp_convention":"f4de","n_modp_f4de":..,
//  "n_modp_clear":..,"dnc_excused":..,"merged":..,"frames":..,
//  "frames_with_matches":..}
nlohmann::json ResultToJson(const EvaluationResult& result);

// Parses "A:B" (inclusive, 0-based), "A:" (from A to the end) or ":B" into
// options->first_frame / last_frame. Throws aerostack::Error naming `flag`.
void ParseFrameRange(const std::string& text, const std::string& flag, EvaluationOptions* options);

// Parses a comma-separated list of class names or numbers ("motorcycle,6");
// "none" or "" gives the empty set. Throws aerostack::Error naming `flag`.
std::set<ObjectClass> ParseClassList(const std::string& text, const std::string& flag);

}  // namespace aerostack
