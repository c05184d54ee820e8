// `aerostack config --defaults`: prints the full default config with comments.
// `aerostack config --check FILE`: validates a config file.
#include <cstdio>

#include "aerostack/cli/command_registry.h"
#include "aerostack/cli/option_sets.h"
#include "aerostack/io/config.h"

namespace aerostack::cli {
namespace {

CommandRun SetUp(CLI::App* sub) {
  struct State {
    bool defaults = false;
    std::string check;
  };
  auto state = std::make_shared<State>();
  sub->add_flag("--defaults", state->defaults, "print the full default config with comments");
  sub->add_option("--check", state->check, "validate a config file and print the result");
  return [state] {
    AllOptions options;
    if (!state->check.empty()) {
      ApplyConfigFile(state->check, options.Sets());
      options.Check();
    }
    std::fputs(FormatConfig(options.Sets()).c_str(), stdout);
    return 0;
  };
}

const CommandRegistrar kRegistrar{"config", "Print the default config or validate a config file",
                                  SetUp};

}  // namespace
}  // namespace aerostack::cli
