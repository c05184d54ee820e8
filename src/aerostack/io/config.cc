#include "aerostack/io/config.h"

#include <fmt/core.h>

#include <toml++/toml.h>

#include "aerostack/io/text_fields.h"
#include "aerostack/io/toml_util.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

OptionSet* FindSet(const std::vector<OptionSet*>& sets, std::string_view section) {
  for (OptionSet* s : sets)
    if (s->section() == section) return s;
  return nullptr;
}

void ApplyValue(const OptionSet& set, const OptionField& f, const toml::node& node,
                const std::string& where) {
  const std::string key = set.FullKey(f.key);
  switch (f.kind) {
    case OptionField::Kind::kDouble:
      if (auto v = node.value<double>(); v && (node.is_floating_point() || node.is_integer())) {
        f.set_double(*v);
        return;
      }
      throw Error(fmt::format("{}: {} must be a number", where, key));
    case OptionField::Kind::kInt:
      if (node.is_integer()) {
        f.set_int(*node.value<int64_t>());
        return;
      }
      throw Error(fmt::format("{}: {} must be an integer", where, key));
    case OptionField::Kind::kBool:
      if (node.is_boolean()) {
        f.set_bool(*node.value<bool>());
        return;
      }
      throw Error(fmt::format("{}: {} must be true or false", where, key));
    case OptionField::Kind::kString:
    case OptionField::Kind::kEnum:
      if (node.is_string()) {
        f.set_string(*node.value<std::string>());
        return;
      }
      throw Error(fmt::format("{}: {} must be a string", where, key));
  }
}

}  // namespace

void ApplyConfigText(const std::string& text, const std::string& name,
                     const std::vector<OptionSet*>& sets) {
  const toml::table root = ParseToml(text, name);
  for (const auto& [section_key, section_node] : root) {
    const std::string section(section_key.str());
    OptionSet* set = FindSet(sets, section);
    const std::string where = TomlLocation(name, section_node);
    if (set == nullptr) throw Error(fmt::format("{}: unknown config section [{}]", where, section));
    const toml::table* table = section_node.as_table();
    if (table == nullptr) throw Error(fmt::format("{}: {} must be a table [{}]", where, section, section));
    for (const auto& [key, node] : *table) {
      const std::string k(key.str());
      const std::string at = TomlLocation(name, node);
      const OptionField* f = set->Find(k);
      if (f == nullptr) throw Error(fmt::format("{}: unknown config key {}.{}", at, section, k));
      try {
        ApplyValue(*set, *f, node, at);
      } catch (const Error& e) {
        const std::string msg = e.what();
        if (msg.rfind(name, 0) == 0) throw;
        throw Error(at + ": " + msg);
      }
    }
  }
}

void ApplyConfigFile(const std::string& path, const std::vector<OptionSet*>& sets) {
  ApplyConfigText(ReadTextFile(path, "config file"), path, sets);
}

void ApplyAssignment(const std::string& assignment, const std::vector<OptionSet*>& sets) {
  const size_t eq = assignment.find('=');
  const size_t dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq) {
    throw Error("--set \"" + assignment + "\": expected section.key=value");
  }
  const std::string section = assignment.substr(0, dot);
  const std::string key = assignment.substr(dot + 1, eq - dot - 1);
  OptionSet* set = FindSet(sets, section);
  if (set == nullptr) throw Error("--set: unknown config section [" + section + "]");
  set->SetFromText(key, assignment.substr(eq + 1));
}

std::string FormatConfig(const std::vector<OptionSet*>& sets) {
  std::string out;
  for (const OptionSet* set : sets) {
    out += fmt::format("[{}]\n", set->section());
    for (const auto& f : set->fields()) {
      std::string help = f.help;
      if (f.kind == OptionField::Kind::kEnum) {
        std::string list;
        for (const auto& c : f.choices) {
          if (!list.empty()) list += " | ";
          list += c;
        }
        help += " (" + list + ")";
      }
      out += fmt::format("# {}\n{} = {}\n", help, f.key, f.to_toml());
    }
    out += "\n";
  }
  return out;
}

}  // namespace aerostack
