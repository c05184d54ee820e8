#include "aerostack/io/toml_util.h"

#include <fmt/core.h>

#include "aerostack/util/error.h"

namespace aerostack {

std::string TomlLocation(const std::string& name, const toml::node& node) {
  return fmt::format("{}:{}", name, node.source().begin.line);
}

toml::table ParseToml(const std::string& text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}:{}: invalid TOML: {}", name, e.source().begin.line,
                            std::string(e.description())));
  }
}

}  // namespace aerostack
