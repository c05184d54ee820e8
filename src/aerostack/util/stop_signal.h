// Cooperative stop on SIGINT/SIGTERM: long loops poll StopRequested() after
// each frame, finish the frame, commit their outputs and return.
#pragma once

namespace aerostack {

void InstallStopSignalHandlers();
bool StopRequested();
void RequestStop();  // for tests
void ClearStopRequest();

}  // namespace aerostack
