// Two independent, mostly serial steps of one frame on two cores.
//
// RunSideBySide(own, other) runs `own` on the calling thread and `other` on
// a worker of OpenCV's thread pool if one starts in time; if none does (one
// thread, a nested call, or the other core busy with another stage, as in
// the pipeline's overlapped stages), the caller runs `other` after `own`.
// So the caller never waits for a worker that has not started, and it
// waits for a started one only until that worker's step ends. Both have
// ended when it returns. The steps must not write the same data; their
// results do not depend on which thread ran them.
#pragma once

#include <functional>

namespace aerostack {

void RunSideBySide(const std::function<void()>& own, const std::function<void()>& other);

}  // namespace aerostack
