// Flags shared by the subcommands that run the pipeline (detect, demo,
// experiment, bench). Precedence: defaults < --config FILE < --set k=v <
// named flags (--method, --stacking, ...).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "aerostack/cli/option_sets.h"

namespace aerostack::cli {

struct PipelineFlags {
  std::string config_path;
  std::vector<std::string> assignments;
  std::string method, stacking, init, stack_size, tracker;
  std::optional<int> h_min, height, threads;
  std::optional<std::string> gsd;  // m/px, or "auto"
  std::optional<double> fps;
};

void AddPipelineFlags(CLI::App* app, PipelineFlags* flags);
// Applies the flags onto `options` and validates the result; sets
// options->gsd_given when the flags, the config file or --set give
// pipeline.gsd_m_per_px (--gsd auto: never). Throws aerostack::Error naming
// the offending flag or key.
void ApplyPipelineFlags(const PipelineFlags& flags, AllOptions* options);

}  // namespace aerostack::cli
