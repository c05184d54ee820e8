// Fuzzes the ground-truth / detection text parsers: any input either parses
// or throws aerostack::Error; nothing else (no crash, no other exception).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "aerostack/io/ground_truth.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  aerostack::SetLogLevel(aerostack::LogLevel::kError);
  try {
    aerostack::GroundTruthReadOptions options;
    options.one_based = size % 2 == 1;
    const auto gt = aerostack::ParseGroundTruth(text, "fuzz", options);
    for (const auto& o : gt.objects) {
      if (o.box.w < 0 || o.box.h < 0 || o.frame < 0) __builtin_trap();
    }
  } catch (const aerostack::Error&) {
  }
  return 0;
}
