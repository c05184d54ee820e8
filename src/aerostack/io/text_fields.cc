#include "aerostack/io/text_fields.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/core.h>

#include "aerostack/util/error.h"

namespace aerostack {

std::string Trim(std::string_view s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string_view::npos) return {};
  const size_t b = s.find_last_not_of(" \t\r");
  return std::string(s.substr(a, b - a + 1));
}

// Comma-separated if the line has a comma, else whitespace-separated.
// Trailing empty fields are dropped.
std::vector<std::string> SplitFields(std::string_view line) {
  std::vector<std::string> out;
  const bool commas = line.find(',') != std::string_view::npos;
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i) {
    const bool sep = i == line.size() ||
                     (commas ? line[i] == ',' : (line[i] == ' ' || line[i] == '\t'));
    if (!sep) continue;
    std::string field = Trim(line.substr(start, i - start));
    if (commas || !field.empty()) out.push_back(std::move(field));
    start = i + 1;
  }
  while (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

double ParseNumber(const std::string& field, const std::string& where, const char* what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  if (field.empty() || end != field.c_str() + field.size() || errno == ERANGE || !std::isfinite(v)) {
    throw Error(fmt::format("{}: {} \"{}\" is not a number", where, what, field));
  }
  return v;
}

int ParseInteger(const std::string& field, const std::string& where, const char* what) {
  const double v = ParseNumber(field, where, what);
  if (v != std::floor(v) || v < -2147483648.0 || v > 2147483647.0) {
    throw Error(fmt::format("{}: {} \"{}\" is not an integer in the int range", where, what, field));
  }
  return static_cast<int>(v);
}

void ForEachDataLine(std::string_view text, const std::string& name,
                     const std::function<void(const std::vector<std::string>&,
                                              const std::string&)>& fn) {
  size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') continue;
    fn(SplitFields(line), fmt::format("{}:{}", name, line_no));
  }
}

bool ParseFrameSize(std::string_view text, int* width, int* height) {
  const size_t x = text.find_first_of("xX");
  if (x == std::string_view::npos) return false;
  const auto parse = [](std::string_view digits, int* out) {
    if (digits.empty() || digits.size() > 6) return false;
    int v = 0;
    for (char c : digits) {
      if (c < '0' || c > '9') return false;
      v = 10 * v + (c - '0');
    }
    if (v <= 0) return false;
    *out = v;
    return true;
  };
  int w = 0, h = 0;
  if (!parse(text.substr(0, x), &w) || !parse(text.substr(x + 1), &h)) return false;
  *width = w;
  *height = h;
  return true;
}

std::string ReadTextFile(const std::string& path, const char* what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(fmt::format("{}: is a directory, expected a {}", path, what));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open {}", path, what));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace aerostack
