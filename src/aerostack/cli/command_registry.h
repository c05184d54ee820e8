// Subcommand table of the `aerostack` binary.
//
// Each subcommand lives in its own <name>_command.cc and registers itself:
//   static const CommandRegistrar kRegistrar{"eval", "Score detections", SetUp};
// where SetUp(CLI::App* sub) declares the subcommand's flags (binding them to
// option structs) and returns the function that runs it and gives the exit
// code. Errors for bad input are thrown as aerostack::Error; main() prints
// them as one line and exits 1.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace aerostack::cli {

using CommandRun = std::function<int()>;
using CommandSetUp = std::function<CommandRun(CLI::App* sub)>;

struct CommandEntry {
  std::string name;
  std::string description;
  CommandSetUp set_up;
};

std::vector<CommandEntry>& CommandTable();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string description, CommandSetUp set_up) {
    CommandTable().push_back({std::move(name), std::move(description), std::move(set_up)});
  }
};

}  // namespace aerostack::cli
