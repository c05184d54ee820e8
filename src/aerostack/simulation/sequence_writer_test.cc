// WriteSimulation writes a folder that the io readers take back unchanged:
// frames equal the in-memory simulator's, gt and homography files hold its
// ground truth, and scene.toml reproduces the options.
#include "aerostack/simulation/sequence_writer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>

#include "aerostack/io/config.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/io/homography_io.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

TEST(SequenceWriterTest, FolderRoundTripsThroughTheIoReaders) {
  SimulationOptions o;
  o.preset = "dense";
  o.width = 480;
  o.height = 320;
  o.frames = 6;
  o.seed = 5;
  const std::string dir = testing::MakeTempDir();
  SimulationWriteOptions w;
  w.progress = false;
  const SimulationWriteSummary summary = WriteSimulation(o, dir, w);
  EXPECT_EQ(summary.frames, 6);

  Simulator sim(o);
  auto source = FrameSource::Open(dir);
  ASSERT_TRUE(source->sidecar_dir().has_value());
  const GroundTruth moving = ReadGroundTruth(dir + "/gt_moving.txt");
  const GroundTruth standing = ReadGroundTruth(dir + "/gt_static.txt");
  EXPECT_EQ(static_cast<long long>(moving.objects.size()), summary.moving_boxes);
  EXPECT_EQ(static_cast<long long>(standing.objects.size()), summary.static_boxes);
  EXPECT_GT(summary.moving_boxes, 0);
  const auto homographies = ReadHomographies(dir + "/homographies.txt");
  ASSERT_EQ(homographies.size(), 6u);
  SimulatedFrame f;
  cv::Mat read;
  while (sim.Next(&f)) {
    ASSERT_TRUE(source->Read(&read));
    EXPECT_EQ(cv::countNonZero(read != f.image), 0) << "frame " << f.index;
    const Homography& H = homographies.at(f.index);
    for (int i = 0; i < 9; ++i)
      EXPECT_NEAR(H.val[i], f.H_curr_from_prev.val[i], 1e-9 * (1 + std::abs(H.val[i])));
    std::vector<GtObject> want_moving, got_moving = moving.Frame(f.index);
    for (const auto& obj : f.objects)
      if (obj.moving) want_moving.push_back(obj.gt);
    ASSERT_EQ(got_moving.size(), want_moving.size());
    for (size_t k = 0; k < want_moving.size(); ++k) {
      EXPECT_EQ(got_moving[k].id, want_moving[k].id);
      EXPECT_EQ(got_moving[k].box, want_moving[k].box);
      EXPECT_EQ(got_moving[k].consider, want_moving[k].consider);
      EXPECT_EQ(got_moving[k].object_class, want_moving[k].object_class);
      EXPECT_NEAR(got_moving[k].visibility, want_moving[k].visibility, 1e-3);
    }
  }
  EXPECT_FALSE(source->Read(&read));

  // scene.toml restores every option.
  SimulationOptions restored;
  OptionSet set(SimulationOptions::kSection);
  restored.DescribeFields(&set);
  ApplyConfigFile(dir + "/scene.toml", {&set});
  EXPECT_EQ(FormatSimulationConfig(restored), FormatSimulationConfig(o));
  EXPECT_EQ(restored.preset, "dense");
  EXPECT_EQ(restored.seed, 5);
  EXPECT_EQ(restored.width, 480);
}

TEST(SequenceWriterTest, VideoHoldsTheFrames) {
  SimulationOptions o;
  o.preset = "calm";
  o.width = 320;
  o.height = 240;
  o.frames = 5;
  for (const char* ext : {".avi", ".mp4"}) {
    const std::string dir = testing::MakeTempDir();
    SimulationWriteOptions w;
    w.progress = false;
    w.video_path = dir + "/video" + ext;
    WriteSimulation(o, dir, w);
    auto video = FrameSource::Open(w.video_path);
    auto frames = FrameSource::Open(dir);
    cv::Mat from_video, from_png, diff;
    int n = 0;
    while (frames->Read(&from_png)) {
      ASSERT_TRUE(video->Read(&from_video)) << ext << " frame " << n;
      ASSERT_EQ(from_video.size(), from_png.size());
      cv::absdiff(from_video, from_png, diff);
      EXPECT_LT(cv::mean(diff)[0], 6.0) << ext << " frame " << n;  // lossy codec
      ++n;
    }
    EXPECT_EQ(n, 5);
    EXPECT_FALSE(video->Read(&from_video));
  }
}

TEST(SequenceWriterTest, BadOptionsFailBeforeWriting) {
  SimulationOptions o;
  o.preset = "nowhere";
  const std::string dir = testing::MakeTempDir() + "/out";
  EXPECT_THROW(WriteSimulation(o, dir), Error);
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// A small calm clip of `frames` frames, for the rewriting tests.
SimulationOptions TinyCalm(int frames) {
  SimulationOptions o;
  o.preset = "calm";
  o.width = 160;
  o.height = 120;
  o.frames = frames;
  return o;
}

void WriteQuietly(const SimulationOptions& o, const std::string& dir) {
  SimulationWriteOptions w;
  w.progress = false;
  WriteSimulation(o, dir, w);
}

// Rewriting a folder with a shorter sequence leaves only the new frames, and
// its scene.toml describes them.
TEST(SequenceWriterTest, RewriteWithFewerFramesRemovesTheStaleOnes) {
  namespace fs = std::filesystem;
  SimulationOptions o = TinyCalm(5);
  const std::string dir = testing::MakeTempDir();
  WriteQuietly(o, dir);
  const fs::path other = fs::path(dir) / "frames" / "notes.txt";
  std::FILE* f = std::fopen(other.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
  o.frames = 2;
  o.seed = 7;
  WriteQuietly(o, dir);
  auto source = FrameSource::Open(dir);
  cv::Mat read;
  int n = 0;
  while (source->Read(&read)) ++n;
  EXPECT_EQ(n, 2);
  EXPECT_TRUE(fs::exists(other));  // not a frame of ours
  SimulationOptions restored;
  OptionSet set(SimulationOptions::kSection);
  restored.DescribeFields(&set);
  ApplyConfigFile(dir + "/scene.toml", {&set});
  EXPECT_EQ(FormatSimulationConfig(restored), FormatSimulationConfig(o));
}

// A write that fails part-way leaves no scene.toml: the folder of an earlier,
// complete sequence must not pass for the new one (the experiment runner
// reuses a folder whose scene.toml matches the options).
TEST(SequenceWriterTest, FailedRewriteLeavesNoSceneFile) {
  namespace fs = std::filesystem;
  SimulationOptions o = TinyCalm(4);
  const std::string dir = testing::MakeTempDir();
  WriteQuietly(o, dir);
  ASSERT_TRUE(fs::exists(fs::path(dir) / "scene.toml"));
  // Frame 2 cannot be written where a folder of that name stands.
  fs::remove(fs::path(dir) / "frames" / "000002.png");
  fs::create_directory(fs::path(dir) / "frames" / "000002.png");
  o.seed = 9;
  EXPECT_THROW(WriteQuietly(o, dir), Error);
  EXPECT_FALSE(fs::exists(fs::path(dir) / "scene.toml"));
}

}  // namespace
}  // namespace aerostack
