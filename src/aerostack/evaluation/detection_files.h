// Reads detection files for scoring, in either format the pipeline writes
// (io/detections.h): MOTChallenge CSV (also MOT gt lines, and the simple
// "frame,x,y,w,h" ground-truth form, so a GT file can be scored against
// itself) or JSON Lines
// (".jsonl": one {"frame":N,"detections":[{"x":..,"y":..,"w":..,"h":..}]}
// object per line; "id" is the track id, -1 without; "stack_id" and "source"
// are kept, and the frame's "t_s" becomes FrameDetections::time_s). The format is chosen by the file extension.
#pragma once

#include <string>
#include <vector>

#include "aerostack/io/detections.h"

namespace aerostack {

// Throws aerostack::Error with file:line for unreadable or malformed input.
std::vector<FrameDetections> ReadDetectionsFile(const std::string& path, bool one_based_frames);

}  // namespace aerostack
