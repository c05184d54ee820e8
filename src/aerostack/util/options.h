// Reflection of option structs, so config files, the command line and
// `aerostack config --defaults` share one description of every option.
//
// Each stage's XxxOptions struct has
//   static constexpr const char* kSection = "xxx";
//   void DescribeFields(OptionSet* set);   // one set->Add(...) per field
//   void Check() const;                    // CheckFields(*this) + cross-field rules
// Fields are added with their help text (meaning and unit) and an allowed
// range; the range is enforced whenever a value is set from text and by
// CheckFields(), with a message that names "section.key" and the value.
#pragma once

#include <functional>
#include <initializer_list>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "aerostack/util/error.h"

namespace aerostack {

struct OptionField {
  enum class Kind { kDouble, kInt, kBool, kString, kEnum };
  std::string key;
  std::string help;
  Kind kind = Kind::kDouble;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // kEnum only
  // Current value as it would be written in TOML (strings quoted).
  std::function<std::string()> to_toml;
  // Current value as plain text (strings unquoted).
  std::function<std::string()> to_text;
  // Numeric value for range checks (kDouble/kInt only).
  std::function<double()> numeric;
  // Setters; throw aerostack::Error naming the key on bad input.
  std::function<void(double)> set_double;
  std::function<void(long long)> set_int;
  std::function<void(bool)> set_bool;
  std::function<void(const std::string&)> set_string;
};

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

class OptionSet {
 public:
  explicit OptionSet(std::string section) : section_(std::move(section)) {}

  void Add(const std::string& key, double* value, const std::string& help,
           Range range = {});
  void Add(const std::string& key, int* value, const std::string& help,
           Range range = {});
  void Add(const std::string& key, bool* value, const std::string& help);
  void Add(const std::string& key, std::string* value, const std::string& help);

  // Enums round-trip through ToString(E) / FromString(std::string_view, E*).
  template <typename E>
  void AddEnum(const std::string& key, E* value, const std::string& help,
               std::initializer_list<E> all_values);

  const std::string& section() const { return section_; }
  const std::vector<OptionField>& fields() const { return fields_; }
  const OptionField* Find(std::string_view key) const;

  // Sets `key` from command-line text ("1.5", "true", "median").
  void SetFromText(const std::string& key, const std::string& text) const;
  // Throws aerostack::Error if any numeric field is outside its range.
  void ValidateRanges() const;
  // "section.key" for messages.
  std::string FullKey(const std::string& key) const { return section_ + "." + key; }

 private:
  OptionField& NewField(const std::string& key, const std::string& help,
                        OptionField::Kind kind);
  std::string section_;
  std::vector<OptionField> fields_;
};

// An option set (section O::kSection) bound to *options, valid while *options
// lives: for config files and --set assignments.
template <typename O>
std::unique_ptr<OptionSet> BindOptions(O* options) {
  auto set = std::make_unique<OptionSet>(O::kSection);
  options->DescribeFields(set.get());
  return set;
}

// Validates the ranges declared in O::DescribeFields for a value of O.
template <typename O>
void CheckFields(const O& options) {
  O copy = options;
  OptionSet set(O::kSection);
  copy.DescribeFields(&set);
  set.ValidateRanges();
}

// Throws aerostack::Error("section.key = value: reason") unless ok.
void CheckOption(bool ok, std::string_view section, std::string_view key,
                 double value, std::string_view reason);

std::string FormatNumber(double v);

// FromString for an enum with a ToString(E): the value among `all` whose
// name is `s`. For writing `bool FromString(std::string_view, E*)` in one line.
template <typename E>
bool EnumFromString(std::string_view s, std::initializer_list<E> all, E* out) {
  for (E e : all) {
    if (ToString(e) == s) {
      *out = e;
      return true;
    }
  }
  return false;
}

template <typename E>
void OptionSet::AddEnum(const std::string& key, E* value, const std::string& help,
                        std::initializer_list<E> all_values) {
  OptionField& f = NewField(key, help, OptionField::Kind::kEnum);
  for (E e : all_values) f.choices.emplace_back(ToString(e));
  f.to_text = [value] { return std::string(ToString(*value)); };
  f.to_toml = [value] { return "\"" + std::string(ToString(*value)) + "\""; };
  const std::string full = FullKey(key);
  std::vector<std::string> choices = f.choices;
  f.set_string = [value, full, choices](const std::string& text) {
    E parsed{};
    if (!FromString(text, &parsed)) {
      std::string list;
      for (const auto& c : choices) {
        if (!list.empty()) list += '|';
        list += c;
      }
      throw Error(full + " = \"" + text + "\": expected one of " + list);
    }
    *value = parsed;
  };
}

}  // namespace aerostack
