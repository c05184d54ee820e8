// Damaged and irregular video through the runner, on clips made here from
// simulated frames with the ffmpeg program (skipped when it is missing):
//  - damaged copies of an H.264 clip (bytes overwritten at several places, a
//    cut inside a packet, a zeroed range) process as many frames as a plain
//    frame-by-frame decode that skips failures gets, every output is a
//    complete file, and no FFmpeg line reaches stderr;
//  - a clip with every third frame dropped, written with its real
//    timestamps, gives each frame the simulator's time (FrameResult::time_s,
//    JSON t_s) and reports the gaps.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "aerostack/pipeline/runner.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/logging.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kFps = 25.0;
// Processed frames may differ from the plain decode by this share.
constexpr double kFrameCountTolerance = 0.01;
// FrameResult::time_s against the simulator's frame time, s.
constexpr double kTimeTolerance = 1e-3;

bool HaveFfmpeg() { return std::system("ffmpeg -version > /dev/null 2>&1") == 0; }

std::vector<cv::Mat> SimulateFrames(int frames, int seed) {
  SimulationOptions options;
  options.preset = "calm";
  options.width = 480;
  options.height = 270;
  options.frames = frames;
  options.seed = seed;
  options.fps = kFps;
  Simulator sim(options);
  std::vector<cv::Mat> out;
  SimulatedFrame f;
  while (sim.Next(&f)) out.push_back(f.image.clone());
  return out;
}

// Writes dir/0000.png, dir/0001.png, ...
void WritePngs(const std::vector<cv::Mat>& frames, const std::string& dir) {
  fs::create_directories(dir);
  for (size_t i = 0; i < frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/%04zu.png", i);
    ASSERT_TRUE(cv::imwrite(dir + name, frames[i]));
  }
}

void Ffmpeg(const std::string& args) {
  const std::string cmd = "ffmpeg -v error -y " + args + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Offset and size of the top-level 'mdat' box of an MP4 (0, 0 if none).
std::pair<size_t, size_t> FindMdat(const std::string& b) {
  size_t at = 0;
  while (at + 8 <= b.size()) {
    const auto u = [&](size_t i) { return static_cast<size_t>(static_cast<unsigned char>(b[i])); };
    const size_t size = u(at) << 24 | u(at + 1) << 16 | u(at + 2) << 8 | u(at + 3);
    if (b.compare(at + 4, 4, "mdat") == 0) return {at, std::min(size, b.size() - at)};
    if (size < 8) break;
    at += size;
  }
  return {0, 0};
}

// The reference: OpenCV reads frame by frame, a failed read skipped, for
// `reads` reads (well past the end).
int DecodeSkippingFailures(const std::string& path, int reads) {
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  if (!capture.isOpened()) return 0;
  cv::Mat frame;
  int decoded = 0;
  for (int i = 0; i < reads; ++i) decoded += capture.read(frame) && !frame.empty() ? 1 : 0;
  return decoded;
}

std::vector<nlohmann::json> ReadJsonLines(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));
  return out;
}

struct RunResult {
  PipelineRunSummary summary;
  std::string stderr_text;
};

RunResult RunOn(const std::string& video, const std::string& out_prefix, bool keep_detections) {
  const LogLevel level = GetLogLevel();
  SetLogLevel(LogLevel::kWarning);
  RunOutputs outputs;
  outputs.csv_path = out_prefix + ".csv";
  outputs.jsonl_path = out_prefix + ".jsonl";
  outputs.progress = false;
  outputs.keep_detections = keep_detections;
  PipelineConfig config;
  config.pipeline.fps = kFps;
  RunResult run;
  ::testing::internal::CaptureStderr();
  auto source = FrameSource::Open(video);
  run.summary = RunPipeline(config, source.get(), outputs);
  run.stderr_text = ::testing::internal::GetCapturedStderr();
  SetLogLevel(level);
  return run;
}

enum class Damage { kOverwritten, kCut, kZeroed };

class DamagedVideo : public ::testing::TestWithParam<Damage> {};

TEST_P(DamagedVideo, ProcessesEveryFrameThatDecodesAndWritesCompleteFiles) {
  if (!HaveFfmpeg()) GTEST_SKIP() << "the ffmpeg program is not installed";
  constexpr int kFrames = 100;
  const std::string dir = testing::MakeTempDir();
  WritePngs(SimulateFrames(kFrames, 2), dir + "/png");
  const std::string clip = dir + "/clip.mp4";
  // faststart: the index comes first, so a cut keeps the file readable.
  Ffmpeg("-framerate 25 -i " + dir + "/png/%04d.png -c:v libx264 -g 10 -pix_fmt yuv420p " +
         "-movflags +faststart " + clip);
  std::string bytes = ReadBytes(clip);
  const auto [mdat, mdat_size] = FindMdat(bytes);
  ASSERT_GT(mdat_size, 10000u);
  std::mt19937 rng(11);
  switch (GetParam()) {
    case Damage::kOverwritten:
      for (int place = 0; place < 6; ++place) {
        const size_t at = mdat + 16 + rng() % (mdat_size - 80);
        for (size_t i = at; i < at + 48; ++i) bytes[i] = static_cast<char>(rng());
      }
      break;
    case Damage::kCut:
      bytes.resize(mdat + mdat_size * 6 / 10 + 5);
      break;
    case Damage::kZeroed:
      std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(mdat + mdat_size * 3 / 10),
                bytes.begin() + static_cast<std::ptrdiff_t>(mdat + mdat_size * 4 / 10), '\0');
      break;
  }
  const std::string damaged = dir + "/damaged.mp4";
  WriteBytes(damaged, bytes);

  const int reference = DecodeSkippingFailures(damaged, 10 * kFrames);
  ASSERT_GT(reference, 0);
  const RunResult run = RunOn(damaged, dir + "/out", false);
  const PipelineRunSummary& s = run.summary;
  EXPECT_LE(std::abs(static_cast<double>(s.frames - reference)),
            std::floor(kFrameCountTolerance * reference))
      << "processed " << s.frames << ", frame-by-frame decode " << reference;
  EXPECT_EQ(s.frames + s.skipped_frames, s.last_frame + 1);
  if (GetParam() == Damage::kZeroed) {
    EXPECT_LT(reference, kFrames);  // the damage did cost frames
    EXPECT_GT(s.skipped_frames, 0);
    EXPECT_GT(s.last_frame, kFrames * 4 / 10);  // read on past the zeroed range
  }
  if (GetParam() == Damage::kCut) {
    EXPECT_THAT(s.truncation_message, HasSubstr("video ended after frame"));
  }
  EXPECT_GT(s.decoder_log.errors + s.decoder_log.warnings, 0);
  EXPECT_THAT(run.stderr_text, Not(HasSubstr(" @ 0x")));  // no raw FFmpeg line
  EXPECT_THAT(run.stderr_text, Not(HasSubstr("ffmpeg")));

  // Complete outputs: committed, one JSON line per processed frame, in order.
  EXPECT_FALSE(fs::exists(dir + "/out.jsonl.partial"));
  EXPECT_FALSE(fs::exists(dir + "/out.csv.partial"));
  const std::vector<nlohmann::json> lines = ReadJsonLines(dir + "/out.jsonl");
  ASSERT_EQ(static_cast<long long>(lines.size()), s.frames);
  std::set<int> frames;
  for (size_t k = 0; k < lines.size(); ++k) {
    frames.insert(lines[k]["frame"].get<int>());
    if (k > 0) {
      EXPECT_GT(lines[k]["frame"].get<int>(), lines[k - 1]["frame"].get<int>());
      EXPECT_GT(lines[k]["t_s"].get<double>(), lines[k - 1]["t_s"].get<double>());
    }
  }
  for (const FrameRange& r : s.skipped) {
    for (int f = r.first; f <= r.last; ++f) EXPECT_EQ(frames.count(f), 0u) << "skipped frame " << f;
  }
  std::ifstream csv(dir + "/out.csv");
  std::string line;
  while (std::getline(csv, line)) {
    EXPECT_EQ(frames.count(std::stoi(line.substr(0, line.find(',')))), 1u) << line;
  }
}

INSTANTIATE_TEST_SUITE_P(Damages, DamagedVideo,
                         ::testing::Values(Damage::kOverwritten, Damage::kCut, Damage::kZeroed),
                         [](const auto& info) {
                           switch (info.param) {
                             case Damage::kOverwritten:
                               return std::string("BytesOverwritten");
                             case Damage::kCut:
                               return std::string("CutInsideAPacket");
                             case Damage::kZeroed:
                               return std::string("ZeroedRange");
                           }
                           return std::string();
                         });

TEST(VariableFrameRate, EveryThirdFrameDroppedKeepsTheSimulatorsTimes) {
  if (!HaveFfmpeg()) GTEST_SKIP() << "the ffmpeg program is not installed";
  constexpr int kSimulated = 90;
  const std::string dir = testing::MakeTempDir();
  const std::vector<cv::Mat> all = SimulateFrames(kSimulated, 4);
  std::vector<cv::Mat> kept;
  std::vector<double> sim_time_s;  // simulator time of each kept frame
  for (int i = 0; i < kSimulated; ++i) {
    if (i % 3 == 2) continue;
    kept.push_back(all[i]);
    sim_time_s.push_back(i / kFps);
  }
  WritePngs(kept, dir + "/png");
  // Kept frame k is simulator frame floor(3k / 2); its pts says so.
  // No B-frames: OpenCV gives the frames flushed from a reordering decoder
  // at the end no timestamp.
  const std::string clip = dir + "/vfr.mkv";
  Ffmpeg("-framerate 25 -i " + dir + "/png/%04d.png -vf 'setpts=floor(3*N/2)/(25*TB)' " +
         "-fps_mode passthrough -c:v libx264 -bf 0 -pix_fmt yuv420p " + clip);

  const RunResult run = RunOn(clip, dir + "/out", true);
  const PipelineRunSummary& s = run.summary;
  ASSERT_EQ(s.frames, static_cast<long long>(kept.size()));
  ASSERT_EQ(s.frames_out.size(), kept.size());
  const std::vector<nlohmann::json> lines = ReadJsonLines(dir + "/out.jsonl");
  ASSERT_EQ(lines.size(), kept.size());
  for (size_t k = 0; k < kept.size(); ++k) {
    EXPECT_EQ(s.frames_out[k].frame, static_cast<int>(k));  // the file's own frame numbers
    EXPECT_NEAR(s.frames_out[k].time_s, sim_time_s[k], kTimeTolerance) << "frame " << k;
    EXPECT_NEAR(lines[k]["t_s"].get<double>(), sim_time_s[k], kTimeTolerance) << "frame " << k;
  }
  EXPECT_EQ(s.skipped_frames, 0);
  EXPECT_EQ(s.timestamps_repaired, 0);
  EXPECT_TRUE(s.truncation_message.empty()) << s.truncation_message;
  // Intervals 40, 80, 40, ... ms: a gap after every odd frame.
  EXPECT_TRUE(s.timing.irregular_timing());
  EXPECT_NEAR(s.timing.base_interval_s, 1 / kFps, kTimeTolerance);
  const int gaps = static_cast<int>(kept.size()) / 2 - (kept.size() % 2 == 0 ? 1 : 0);
  EXPECT_EQ(s.timing.gaps, gaps);
  ASSERT_FALSE(s.timing.gap_after.empty());
  EXPECT_EQ(s.timing.gap_after.front(), (FrameRange{1, 1}));
  EXPECT_EQ(s.timing.gap_after.back().first % 2, 1);
  EXPECT_THAT(s.timing.Message(), HasSubstr("gaps"));
}

}  // namespace
}  // namespace aerostack
