#include "aerostack/util/error.h"

namespace aerostack {

void ThrowInternal(const char* file, int line, const char* expr,
                   const std::string& what) {
  std::string msg(file);
  msg.append(":").append(std::to_string(line)).append(": check failed: ").append(expr);
  if (!what.empty()) msg.append(": ").append(what);
  throw InternalError(msg);
}

}  // namespace aerostack
