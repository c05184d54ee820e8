// The --tracks file: one CSV line per finished track, written as tracks end
// (flushed per line, complete on Ctrl-C: util/atomic_file.h).
//   id,first_frame,last_frame,frames,duration_s,mean_speed_kmh,max_speed_kmh,path_length_m
// frames counts the frames with a detection; see tracker.h for the speeds.
#pragma once

#include <string>
#include <vector>

#include "aerostack/tracking/tracker.h"
#include "aerostack/util/atomic_file.h"

namespace aerostack {

inline constexpr const char* kTrackFileHeader =
    "id,first_frame,last_frame,frames,duration_s,mean_speed_kmh,max_speed_kmh,path_length_m";

std::string FormatTrackLine(const TrackSummary& track);

class TrackFileWriter {
 public:
  // Throws aerostack::Error if the file cannot be created.
  explicit TrackFileWriter(const std::string& path);
  void Write(const std::vector<TrackSummary>& tracks);
  void Commit() { file_.Commit(); }

 private:
  AtomicOutputFile file_;
};

// Reads a --tracks file. Throws aerostack::Error naming file:line.
std::vector<TrackSummary> ReadTrackFile(const std::string& path);

}  // namespace aerostack
