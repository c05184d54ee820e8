#include "aerostack/cli/option_sets.h"

#include <fmt/core.h>

namespace aerostack::cli {

AllOptions::AllOptions() {
  sets_.push_back(BindOptions(&input));
  for (auto& set : BindOptionSets(&pipeline)) sets_.push_back(std::move(set));
  sets_.push_back(BindOptions(&evaluation));
  sets_.push_back(BindOptions(&gsd_estimate));
}

std::vector<OptionSet*> AllOptions::Sets() {
  std::vector<OptionSet*> out;
  for (auto& s : sets_) out.push_back(s.get());
  return out;
}

void AllOptions::BeginGsdCapture() {
  default_gsd_ = pipeline.pipeline.gsd_m_per_px;
  pipeline.pipeline.gsd_m_per_px = 0;
}

void AllOptions::EndGsdCapture(bool estimate) {
  double& gsd = pipeline.pipeline.gsd_m_per_px;
  gsd_given = gsd != 0 && !estimate;
  if (!gsd_given) gsd = default_gsd_;
}

void AllOptions::Check() const {
  input.Check();
  pipeline.Check();
  evaluation.Check();
  gsd_estimate.Check();
  // One frame rate: input.fps replaces the container's, pipeline.fps converts
  // km/h and seconds; a value given to both must be the same (--fps sets both).
  CheckOption(input.fps <= 0 || input.fps == pipeline.pipeline.fps, "input", "fps", input.fps,
              fmt::format("differs from pipeline.fps = {}: give the input's frame rate once "
                          "(--fps sets both)",
                          pipeline.pipeline.fps));
}

}  // namespace aerostack::cli
