#include "aerostack/util/stop_signal.h"

#include <atomic>
#include <csignal>

namespace aerostack {
namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void HandleStop(int) { g_stop = 1; }
}  // namespace

void InstallStopSignalHandlers() {
  std::signal(SIGINT, HandleStop);
  std::signal(SIGTERM, HandleStop);
}
bool StopRequested() { return g_stop != 0; }
void RequestStop() { g_stop = 1; }
void ClearStopRequest() { g_stop = 0; }

}  // namespace aerostack
