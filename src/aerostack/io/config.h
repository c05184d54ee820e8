// TOML config files for the option structs (see util/options.h).
//
// A file holds one table per option section:
//   [stacking]
//   init = "detections"
//   h_min = 25
// Unknown sections or keys, wrong value types and out-of-range values throw
// aerostack::Error naming "section.key" (and the file).
#pragma once

#include <string>
#include <vector>

#include "aerostack/util/options.h"

namespace aerostack {

void ApplyConfigFile(const std::string& path, const std::vector<OptionSet*>& sets);
void ApplyConfigText(const std::string& text, const std::string& name,
                     const std::vector<OptionSet*>& sets);
// "section.key=value" from the command line (--set).
void ApplyAssignment(const std::string& assignment, const std::vector<OptionSet*>& sets);
// The full config with every current value and its help as a comment.
std::string FormatConfig(const std::vector<OptionSet*>& sets);

}  // namespace aerostack
