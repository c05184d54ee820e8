#include "aerostack/io/ffmpeg_log.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <string>

extern "C" {
#include <libavutil/log.h>
}

#include "aerostack/util/logging.h"

namespace aerostack {
namespace {

std::mutex g_mutex;
FfmpegLogCounts g_totals;

// FFmpeg may emit a line in several calls; each thread assembles its own.
thread_local std::string t_pending;

void Callback(void* avcl, int level, const char* format, va_list args) {
  // Verbose/debug/trace lines are dropped unless aerostack logs debug lines.
  if (level > AV_LOG_INFO) return;
  if (level == AV_LOG_INFO && GetLogLevel() < LogLevel::kDebug) return;
  char buf[1024];
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(buf, sizeof(buf), format, copy);
  va_end(copy);
  if (n < 0) return;
  t_pending.append(buf, std::min<size_t>(static_cast<size_t>(n), sizeof(buf) - 1));
  if (t_pending.empty() || t_pending.back() != '\n') {
    if (t_pending.size() < 4096) return;  // a runaway partial line is flushed as is
  }
  while (!t_pending.empty() && (t_pending.back() == '\n' || t_pending.back() == '\r')) {
    t_pending.pop_back();
  }
  const AVClass* avc = avcl != nullptr ? *static_cast<AVClass**>(avcl) : nullptr;
  const char* component = avc != nullptr && avc->item_name != nullptr ? avc->item_name(avcl) : "";
  std::string line;
  line.swap(t_pending);
  HandleFfmpegLogLine(level, component != nullptr ? component : "", line);
}

}  // namespace

void HandleFfmpegLogLine(int level, std::string_view component, std::string_view message) {
  if (message.empty()) return;
  const std::string text = component.empty() ? std::string(message)
                                             : std::string(component) + ": " + std::string(message);
  if (level <= AV_LOG_WARNING) {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (level <= AV_LOG_ERROR) {
      ++g_totals.errors;
      g_totals.last_error = text;
    } else {
      ++g_totals.warnings;
    }
  }
  if (level <= AV_LOG_WARNING) {
    LogInfo("ffmpeg {}", text);
  } else {
    LogDebug("ffmpeg {}", text);
  }
}

void RouteFfmpegLog() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(&Callback); });
}

FfmpegLogCounts FfmpegLogTotals() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_totals;
}

FfmpegLogCounts FfmpegLogSince(const FfmpegLogCounts& since) {
  std::lock_guard<std::mutex> lock(g_mutex);
  FfmpegLogCounts out;
  out.errors = g_totals.errors - since.errors;
  out.warnings = g_totals.warnings - since.warnings;
  if (out.errors > 0) out.last_error = g_totals.last_error;
  return out;
}

}  // namespace aerostack
