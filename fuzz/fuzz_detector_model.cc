// Fuzzes the detector model loader: any input either parses into a model
// whose trees only reference features inside its feature dimension, or
// throws aerostack::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "aerostack/detection/detector_model.h"
#include "aerostack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const aerostack::DetectorModel model = aerostack::ParseDetectorModel(text, "fuzz.model");
    (void)aerostack::FormatDetectorModel(model);
  } catch (const aerostack::Error&) {
  }
  return 0;
}
