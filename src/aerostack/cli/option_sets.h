// Every option struct of the pipeline, gathered for config files, --set and
// `aerostack config --defaults`.
#pragma once

#include <memory>
#include <vector>

#include "aerostack/io/frame_source.h"
#include "aerostack/util/options.h"

namespace aerostack::cli {

class AllOptions {
 public:
  AllOptions();
  FrameSourceOptions input;

  // Option sets bound to the fields above (valid while *this lives).
  std::vector<OptionSet*> Sets();
  void Check() const;

 private:
  std::vector<std::unique_ptr<OptionSet>> sets_;
};

}  // namespace aerostack::cli
