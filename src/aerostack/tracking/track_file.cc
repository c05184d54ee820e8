#include "aerostack/tracking/track_file.h"

#include <fmt/core.h>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"

namespace aerostack {

std::string FormatTrackLine(const TrackSummary& t) {
  return fmt::format("{},{},{},{},{:.3f},{:.2f},{:.2f},{:.2f}\n", t.id, t.first_frame,
                     t.last_frame, t.frames, t.duration_s, t.mean_speed_kmh, t.max_speed_kmh,
                     t.path_length_m);
}

TrackFileWriter::TrackFileWriter(const std::string& path) : file_(path) {
  file_.Write(std::string(kTrackFileHeader) + "\n");
  file_.Flush();
}

void TrackFileWriter::Write(const std::vector<TrackSummary>& tracks) {
  if (tracks.empty()) return;
  std::string text;
  for (const TrackSummary& t : tracks) text += FormatTrackLine(t);
  file_.Write(text);
  file_.Flush();
}

std::vector<TrackSummary> ReadTrackFile(const std::string& path) {
  std::vector<TrackSummary> out;
  ForEachDataLine(ReadTextFile(path, "tracks file"), path,
                  [&](const std::vector<std::string>& f, const std::string& where) {
                    if (!f.empty() && f[0] == "id") return;  // header
                    if (f.size() != 8) {
                      throw Error(fmt::format("{}: expected 8 fields ({}), got {}", where,
                                              kTrackFileHeader, f.size()));
                    }
                    TrackSummary t;
                    t.id = ParseInteger(f[0], where, "id");
                    t.first_frame = ParseInteger(f[1], where, "first_frame");
                    t.last_frame = ParseInteger(f[2], where, "last_frame");
                    t.frames = ParseInteger(f[3], where, "frames");
                    t.duration_s = ParseNumber(f[4], where, "duration_s");
                    t.mean_speed_kmh = ParseNumber(f[5], where, "mean_speed_kmh");
                    t.max_speed_kmh = ParseNumber(f[6], where, "max_speed_kmh");
                    t.path_length_m = ParseNumber(f[7], where, "path_length_m");
                    if (t.last_frame < t.first_frame) {
                      throw Error(fmt::format("{}: last_frame {} before first_frame {}", where,
                                              t.last_frame, t.first_frame));
                    }
                    out.push_back(t);
                  });
  return out;
}

}  // namespace aerostack
