// A benchmark's entry point: runs its body and turns an exception (a
// missing detector model, an unreadable clip, a bad option) into one error
// line and exit status 1, as the command-line tool does, instead of an abort.
#pragma once

#include <cstdio>
#include <exception>

namespace aerostack {

inline int RunReportingErrors(int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace aerostack
