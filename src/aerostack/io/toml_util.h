// TOML parsing with error messages that name the file and line, shared by
// config files (config.h) and experiment files (evaluation/experiment.h).
#pragma once

#include <toml++/toml.h>

#include <string>

namespace aerostack {

// "name:line" of `node`, the prefix of every message about it.
std::string TomlLocation(const std::string& name, const toml::node& node);

// Parses `text`; a syntax error throws aerostack::Error
// "name:line: invalid TOML: <what>".
toml::table ParseToml(const std::string& text, const std::string& name);

}  // namespace aerostack
