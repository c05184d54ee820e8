// Fuzzes the TOML config reader against a representative option set: any
// input either applies or throws aerostack::Error, and every value that was
// applied is within its declared range.
#include <cstddef>
#include <cstdint>
#include <string>

#include "aerostack/io/config.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/util/error.h"

namespace {
enum class Mode { kA, kB };
std::string_view ToString(Mode m) { return m == Mode::kA ? "a" : "b"; }
bool FromString(std::string_view s, Mode* m) {
  if (s == "a" || s == "b") {
    *m = s == "a" ? Mode::kA : Mode::kB;
    return true;
  }
  return false;
}
struct FuzzOptions {
  static constexpr const char* kSection = "fuzz";
  double q = 0.15;
  int h = 50;
  bool flag = false;
  std::string name;
  Mode mode = Mode::kA;
  void DescribeFields(aerostack::OptionSet* s) {
    s->Add("q", &q, "quantile", aerostack::Range{0.0, 1.0});
    s->Add("h", &h, "height", aerostack::Range{1, 500});
    s->Add("flag", &flag, "flag");
    s->Add("name", &name, "name");
    s->AddEnum("mode", &mode, "mode", {Mode::kA, Mode::kB});
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  aerostack::FrameSourceOptions input;
  FuzzOptions fuzz;
  aerostack::OptionSet input_set(aerostack::FrameSourceOptions::kSection);
  aerostack::OptionSet fuzz_set(FuzzOptions::kSection);
  input.DescribeFields(&input_set);
  fuzz.DescribeFields(&fuzz_set);
  try {
    aerostack::ApplyConfigText(text, "fuzz.toml", {&input_set, &fuzz_set});
  } catch (const aerostack::Error&) {
  }
  // Whatever was applied before an error must be in range.
  try {
    input_set.ValidateRanges();
    fuzz_set.ValidateRanges();
  } catch (const aerostack::Error&) {
    __builtin_trap();
  }
  return 0;
}
