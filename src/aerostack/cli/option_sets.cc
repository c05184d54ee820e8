#include "aerostack/cli/option_sets.h"

namespace aerostack::cli {

namespace {
template <typename O>
std::unique_ptr<OptionSet> Bind(O* options) {
  auto set = std::make_unique<OptionSet>(O::kSection);
  options->DescribeFields(set.get());
  return set;
}
}  // namespace

AllOptions::AllOptions() {
  sets_.push_back(Bind(&input));
  for (auto& set : BindOptionSets(&pipeline)) sets_.push_back(std::move(set));
  sets_.push_back(Bind(&evaluation));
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
}

}  // namespace aerostack::cli
