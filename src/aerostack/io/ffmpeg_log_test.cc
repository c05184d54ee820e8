#include "aerostack/io/ffmpeg_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

extern "C" {
#include <libavutil/log.h>
}

#include "aerostack/util/logging.h"

namespace aerostack {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// Restores the log level a test changes.
class FfmpegLog : public ::testing::Test {
 protected:
  void SetUp() override {
    level_ = GetLogLevel();
    RouteFfmpegLog();
  }
  void TearDown() override { SetLogLevel(level_); }
  LogLevel level_ = LogLevel::kWarning;
};

TEST_F(FfmpegLog, LinesAreCountedAndQuietByDefault) {
  SetLogLevel(LogLevel::kWarning);
  const FfmpegLogCounts before = FfmpegLogTotals();
  ::testing::internal::CaptureStderr();
  av_log(nullptr, AV_LOG_ERROR, "Invalid NAL unit size (%d > %d).\n", 1234, 567);
  av_log(nullptr, AV_LOG_WARNING, "partial file\n");
  av_log(nullptr, AV_LOG_INFO, "an informational line\n");
  av_log(nullptr, AV_LOG_DEBUG, "a debug line\n");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "");
  const FfmpegLogCounts since = FfmpegLogSince(before);
  EXPECT_EQ(since.errors, 1);
  EXPECT_EQ(since.warnings, 1);
  EXPECT_EQ(since.last_error, "Invalid NAL unit size (1234 > 567).");
}

TEST_F(FfmpegLog, VerboseShowsEachLineOnceAssembledFromParts) {
  SetLogLevel(LogLevel::kInfo);
  const FfmpegLogCounts before = FfmpegLogTotals();
  ::testing::internal::CaptureStderr();
  av_log(nullptr, AV_LOG_ERROR, "error while decoding ");
  av_log(nullptr, AV_LOG_ERROR, "MB %d %d\n", 13, 2);
  av_log(nullptr, AV_LOG_INFO, "an informational line\n");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "ffmpeg error while decoding MB 13 2\n");
  EXPECT_EQ(FfmpegLogSince(before).errors, 1);
}

TEST_F(FfmpegLog, DebugAlsoShowsInformationalLinesWithoutCountingThem) {
  SetLogLevel(LogLevel::kDebug);
  const FfmpegLogCounts before = FfmpegLogTotals();
  ::testing::internal::CaptureStderr();
  av_log(nullptr, AV_LOG_INFO, "stream 0: h264\n");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, HasSubstr("debug: ffmpeg stream 0: h264"));
  EXPECT_EQ(FfmpegLogSince(before).errors + FfmpegLogSince(before).warnings, 0);
}

TEST_F(FfmpegLog, ComponentNamesTheSource) {
  SetLogLevel(LogLevel::kInfo);
  ::testing::internal::CaptureStderr();
  HandleFfmpegLogLine(AV_LOG_ERROR, "h264", "out of range intra chroma pred mode");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "ffmpeg h264: out of range intra chroma pred mode\n");
  EXPECT_THAT(err, Not(HasSubstr("0x")));
}

}  // namespace
}  // namespace aerostack
