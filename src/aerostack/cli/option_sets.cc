#include "aerostack/cli/option_sets.h"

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

void AllOptions::Check() const {
  input.Check();
  pipeline.Check();
  evaluation.Check();
  gsd_estimate.Check();
}

}  // namespace aerostack::cli
