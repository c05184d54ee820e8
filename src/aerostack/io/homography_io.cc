#include "aerostack/io/homography_io.h"

#include <fmt/core.h>

#include <cmath>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"

namespace aerostack {

std::string FormatHomographyLine(int frame, const Homography& H) {
  std::string line = std::to_string(frame);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) line += fmt::format(" {:.12g}", H(r, c));
  return line + "\n";
}

bool IsRegistered(const Homography& H) { return IsFinite(H) && H != Homography::zeros(); }

std::optional<cv::Point2d> MapThroughChain(const std::map<int, Homography>& H_curr_from_prev,
                                           cv::Point2d p, int from, int to) {
  for (int f = from + 1; f <= to; ++f) {
    const auto it = H_curr_from_prev.find(f);
    if (it == H_curr_from_prev.end() || !IsRegistered(it->second)) return std::nullopt;
    p = Apply(it->second, p);
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  }
  return p;
}

std::map<int, Homography> ReadHomographies(const std::string& path) {
  std::map<int, Homography> out;
  ForEachDataLine(ReadTextFile(path, "homography file"), path,
                  [&](const std::vector<std::string>& f, const std::string& where) {
                    if (f.size() != 10) {
                      throw Error(fmt::format("{}: expected 'frame h11 .. h33' (10 fields), got {}",
                                              where, f.size()));
                    }
                    const int frame = ParseInteger(f[0], where, "frame");
                    Homography H;
                    for (int i = 0; i < 9; ++i) H(i / 3, i % 3) = ParseNumber(f[1 + i], where, "h");
                    out[frame] = H;
                  });
  return out;
}

}  // namespace aerostack
