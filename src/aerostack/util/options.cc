#include "aerostack/util/options.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include <fmt/core.h>

namespace aerostack {

std::string FormatNumber(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    return fmt::format("{:.1f}", v);
  }
  return fmt::format("{}", v);
}

void CheckOption(bool ok, std::string_view section, std::string_view key,
                 double value, std::string_view reason) {
  if (ok) return;
  throw Error(fmt::format("{}.{} = {}: {}", section, key, FormatNumber(value), reason));
}

OptionField& OptionSet::NewField(const std::string& key, const std::string& help,
                                 OptionField::Kind kind) {
  AEROSTACK_CHECK_MSG(Find(key) == nullptr, "duplicate option " + FullKey(key));
  OptionField& f = fields_.emplace_back();
  f.key = key;
  f.help = help;
  f.kind = kind;
  return f;
}

const OptionField* OptionSet::Find(std::string_view key) const {
  for (const auto& f : fields_)
    if (f.key == key) return &f;
  return nullptr;
}

namespace {
std::string RangeText(double lo, double hi) {
  if (std::isinf(lo)) return "<= " + FormatNumber(hi);
  if (std::isinf(hi)) return ">= " + FormatNumber(lo);
  return "in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
}
}  // namespace

void OptionSet::Add(const std::string& key, double* value, const std::string& help,
                    Range range) {
  OptionField& f = NewField(key, help, OptionField::Kind::kDouble);
  f.min = range.min;
  f.max = range.max;
  f.to_text = [value] { return fmt::format("{}", *value); };
  f.to_toml = [value] { return FormatNumber(*value); };
  f.numeric = [value] { return *value; };
  const std::string full = FullKey(key);
  f.set_double = [value, full, range](double v) {
    if (!std::isfinite(v) || v < range.min || v > range.max) {
      throw Error(fmt::format("{} = {}: must be {}", full, v, RangeText(range.min, range.max)));
    }
    *value = v;
  };
  f.set_int = [set = f.set_double](long long v) { set(static_cast<double>(v)); };
}

void OptionSet::Add(const std::string& key, int* value, const std::string& help,
                    Range range) {
  OptionField& f = NewField(key, help, OptionField::Kind::kInt);
  f.min = std::max(range.min, static_cast<double>(std::numeric_limits<int>::min()));
  f.max = std::min(range.max, static_cast<double>(std::numeric_limits<int>::max()));
  f.to_text = [value] { return std::to_string(*value); };
  f.to_toml = f.to_text;
  f.numeric = [value] { return *value; };
  const std::string full = FullKey(key);
  const double lo = f.min, hi = f.max;
  f.set_int = [value, full, lo, hi](long long v) {
    if (static_cast<double>(v) < lo || static_cast<double>(v) > hi) {
      throw Error(fmt::format("{} = {}: must be {}", full, v, RangeText(lo, hi)));
    }
    *value = static_cast<int>(v);
  };
  f.set_double = [full, set = f.set_int](double v) {
    if (v != std::floor(v)) throw Error(fmt::format("{} = {}: must be an integer", full, v));
    set(static_cast<long long>(v));
  };
}

void OptionSet::Add(const std::string& key, bool* value, const std::string& help) {
  OptionField& f = NewField(key, help, OptionField::Kind::kBool);
  f.to_text = [value] { return std::string(*value ? "true" : "false"); };
  f.to_toml = f.to_text;
  f.set_bool = [value](bool v) { *value = v; };
}

void OptionSet::Add(const std::string& key, std::string* value, const std::string& help) {
  OptionField& f = NewField(key, help, OptionField::Kind::kString);
  f.to_text = [value] { return *value; };
  f.to_toml = [value] {
    std::string out = "\"";
    for (char c : *value) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  };
  f.set_string = [value](const std::string& v) { *value = v; };
}

void OptionSet::SetFromText(const std::string& key, const std::string& text) const {
  const OptionField* f = Find(key);
  if (f == nullptr) throw Error("unknown option " + FullKey(key));
  switch (f->kind) {
    case OptionField::Kind::kDouble:
    case OptionField::Kind::kInt: {
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
        throw Error(FullKey(key) + " = \"" + text + "\": expected a number");
      }
      f->set_double(v);
      break;
    }
    case OptionField::Kind::kBool:
      if (text == "true" || text == "1" || text == "on") {
        f->set_bool(true);
      } else if (text == "false" || text == "0" || text == "off") {
        f->set_bool(false);
      } else {
        throw Error(FullKey(key) + " = \"" + text + "\": expected true or false");
      }
      break;
    case OptionField::Kind::kString:
    case OptionField::Kind::kEnum:
      f->set_string(text);
      break;
  }
}

void OptionSet::ValidateRanges() const {
  for (const auto& f : fields_) {
    if (!f.numeric) continue;
    const double v = f.numeric();
    if (!std::isfinite(v) || v < f.min || v > f.max) {
      throw Error(fmt::format("{} = {}: must be {}", FullKey(f.key), FormatNumber(v),
                              RangeText(f.min, f.max)));
    }
  }
}

}  // namespace aerostack
