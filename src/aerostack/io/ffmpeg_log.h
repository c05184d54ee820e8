// FFmpeg's own log lines (libavutil's av_log, which OpenCV's video backend
// uses for decoder messages such as "Invalid NAL unit size" or "error while
// decoding MB 13 2") routed into aerostack's logger instead of raw stderr.
//
// Every line of FFmpeg severity error or warning is counted; the lines are
// shown at -v (aerostack info level) as "ffmpeg h264: <message>", FFmpeg's
// informational lines at -vv (debug). A video source reports the counts of
// its run in one warning line, so a damaged video prints one line per
// problem instead of one per damaged macroblock.
#pragma once

#include <string>
#include <string_view>

namespace aerostack {

struct FfmpegLogCounts {
  long long errors = 0;    // AV_LOG_ERROR and more severe
  long long warnings = 0;  // AV_LOG_WARNING
  std::string last_error;  // the most recent error line ("h264: ..."), "" if none
};

// Installs the routing (av_log_set_callback) once per process; later calls
// do nothing. Every video source calls it before it opens a file.
void RouteFfmpegLog();

// Totals since the routing was installed (all threads, all sources).
FfmpegLogCounts FfmpegLogTotals();

// Counts between an earlier snapshot `since` and now; last_error is the
// most recent error line if any error came after `since`.
FfmpegLogCounts FfmpegLogSince(const FfmpegLogCounts& since);

// Handles one complete FFmpeg line (without the newline) of av_log level
// `level` from the component `component` ("h264", "mov,mp4,m4a,3gp,3g2,mj2"):
// counts it and logs it at the aerostack level above. The routing callback
// calls this; tests call it directly.
void HandleFfmpegLogLine(int level, std::string_view component, std::string_view message);

}  // namespace aerostack
