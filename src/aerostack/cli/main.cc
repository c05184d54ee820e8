// aerostack: moving vehicle detection in top-view aerial video, improved by
// image stacking. One binary, one subcommand per task (see command_registry.h).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <map>
#include <opencv2/core/utils/logger.hpp>

#include "aerostack/cli/command_registry.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

namespace aerostack::cli {

std::vector<CommandEntry>& CommandTable() {
  static std::vector<CommandEntry> table;
  return table;
}

}  // namespace aerostack::cli

int main(int argc, char** argv) {
  using namespace aerostack;
  CLI::App app{
      "aerostack: moving vehicle detection in top-view aerial video, improved by image "
      "stacking (Teutsch, Krueger, Beyerer 2017)"};
  app.require_subcommand(1);
  int verbosity = 0;
  app.add_flag("-v,--verbose", verbosity, "more log output (-vv for debug)");
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "only errors");
  app.set_version_flag("--version", "aerostack 0.1.0");

  auto& table = cli::CommandTable();
  std::sort(table.begin(), table.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, cli::CommandRun> runs;
  try {
    for (const auto& entry : table) {
      CLI::App* sub = app.add_subcommand(entry.name, entry.description);
      runs[sub] = entry.set_up(sub);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  SetLogLevel(quiet ? LogLevel::kError
                    : (verbosity >= 2 ? LogLevel::kDebug
                                      : (verbosity == 1 ? LogLevel::kInfo : LogLevel::kWarning)));
  // OpenCV's own warnings ("imread_(...): can't open/read file") repeat what
  // our one error line says; they show with -vv.
  cv::utils::logging::setLogLevel(verbosity >= 2 ? cv::utils::logging::LOG_LEVEL_WARNING
                                                 : cv::utils::logging::LOG_LEVEL_ERROR);
  try {
    for (auto& [sub, run] : runs) {
      if (sub->parsed()) return run();
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const CLI::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n", e.what());
    return 3;
  }
  return 0;
}
