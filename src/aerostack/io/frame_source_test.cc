#include "aerostack/io/frame_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "aerostack/util/error.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(NaturalLess, OrdersNumbersByValue) {
  EXPECT_TRUE(NaturalLess("f2.png", "f10.png"));
  EXPECT_FALSE(NaturalLess("f10.png", "f2.png"));
  EXPECT_TRUE(NaturalLess("a.png", "b.png"));
  EXPECT_TRUE(NaturalLess("f002.png", "f3.png"));
}

TEST(FrameSource, ReadsEgTest01Completely) {
  const auto path = testing::SharedDataPath("data/egtest01/egTest01.mp4");
  if (!path) GTEST_SKIP() << "../shared/data/egtest01/egTest01.mp4 not present";
  auto source = FrameSource::Open(*path);
  EXPECT_EQ(source->frame_size(), cv::Size(480, 360));
  cv::Mat frame;
  int n = 0;
  while (source->Read(&frame)) {
    ASSERT_EQ(frame.type(), CV_8UC1);
    ASSERT_EQ(source->frame_index(), n);
    ++n;
  }
  EXPECT_EQ(n, 1821);
  EXPECT_FALSE(source->truncated());
}

TEST(FrameSource, TruncatedVideoDeliversDecodedFramesAndSaysWhere) {
  const auto path = testing::SharedDataPath("data/egtest01/egTest01.mp4");
  if (!path) GTEST_SKIP() << "../shared/data/egtest01/egTest01.mp4 not present";
  const std::string dir = testing::MakeTempDir();
  const std::string cut = dir + "/cut.mp4";
  // Write a small MJPEG AVI (index at the end) and chop its tail off.
  {
    auto src = FrameSource::Open(*path);
    cv::VideoWriter w(dir + "/full.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                      src->frame_size(), false);
    ASSERT_TRUE(w.isOpened());
    cv::Mat f;
    for (int i = 0; i < 40 && src->Read(&f); ++i) w.write(f);
  }
  const auto size = fs::file_size(dir + "/full.avi");
  fs::copy_file(dir + "/full.avi", cut);
  fs::resize_file(cut, size / 2);
  std::unique_ptr<FrameSource> source;
  try {
    source = FrameSource::Open(cut);
  } catch (const Error& e) {
    GTEST_SKIP() << "this OpenCV build does not open a truncated AVI: " << e.what();
  }
  cv::Mat frame;
  int n = 0;
  while (source->Read(&frame)) ++n;
  EXPECT_GT(n, 5);
  EXPECT_LT(n, 40);
  if (source->frame_count() > n) {
    EXPECT_TRUE(source->truncated());
    EXPECT_THAT(source->truncation_message(), HasSubstr("video ended after frame"));
  }
}

TEST(FrameSource, BadInputsGiveOneClearError) {
  const std::string dir = testing::MakeTempDir();
  EXPECT_THAT(ErrorOf([&] { FrameSource::Open(dir + "/missing.mp4"); }),
              HasSubstr("no such file"));
  { std::ofstream(dir + "/empty.mp4"); }
  EXPECT_THAT(ErrorOf([&] { FrameSource::Open(dir + "/empty.mp4"); }), HasSubstr("empty"));
  {
    std::ofstream out(dir + "/random.mp4", std::ios::binary);
    std::mt19937 rng(7);
    for (int i = 0; i < 100000; ++i) out.put(static_cast<char>(rng()));
  }
  EXPECT_THAT(ErrorOf([&] { FrameSource::Open(dir + "/random.mp4"); }), HasSubstr("random.mp4"));
  fs::create_directories(dir + "/nothing");
  { std::ofstream(dir + "/nothing/readme.txt") << "x"; }
  EXPECT_THAT(ErrorOf([&] { FrameSource::Open(dir + "/nothing"); }), HasSubstr("no image"));
}

TEST(FrameSource, FolderNaturalOrderConversionAndSizeCheck) {
  const std::string dir = testing::MakeTempDir();
  // Frames 0..10 with value = 10 * index, written as 16-bit colour / 8-bit grey.
  for (int i : {10, 2, 1, 0}) {
    cv::Mat img(24, 32, CV_16UC3, cv::Scalar::all(257.0 * 10 * i));
    cv::imwrite(dir + "/f" + std::to_string(i) + ".png", img);
  }
  { std::ofstream(dir + "/notes.txt") << "not a frame"; }
  auto source = FrameSource::Open(dir);
  cv::Mat frame;
  std::vector<int> values;
  while (source->Read(&frame)) {
    ASSERT_EQ(frame.type(), CV_8UC1);
    values.push_back(frame.at<uint8_t>(0, 0));
  }
  EXPECT_EQ(values, (std::vector<int>{0, 10, 20, 100}));

  cv::imwrite(dir + "/f11.png", cv::Mat(10, 10, CV_8UC1, cv::Scalar(1)));
  auto mixed = FrameSource::Open(dir);
  std::string err = ErrorOf([&] {
    while (mixed->Read(&frame)) {
    }
  });
  EXPECT_THAT(err, HasSubstr("differs from the first frame"));
}

TEST(FrameSource, PatternAndRange) {
  const std::string dir = testing::MakeTempDir();
  for (int i = 0; i < 5; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "/%05d.png", i);
    cv::imwrite(dir + name, cv::Mat(8, 8, CV_8UC1, cv::Scalar(i)));
  }
  FrameSourceOptions options;
  options.first_frame = 1;
  options.max_frames = 3;
  auto source = FrameSource::Open(dir + "/%05d.png", options);
  EXPECT_EQ(source->frame_count(), 3);
  cv::Mat frame;
  std::vector<int> values;
  while (source->Read(&frame)) values.push_back(frame.at<uint8_t>(0, 0));
  EXPECT_EQ(values, (std::vector<int>{1, 2, 3}));
}


// Frames f0..f5 with value 10 * index; f0 is random bytes, f2 a PNG whose
// data after the signature is zeroed.
std::string FolderWithDamagedImages() {
  const std::string dir = testing::MakeTempDir();
  for (int i = 0; i < 6; ++i) {
    cv::imwrite(dir + "/f" + std::to_string(i) + ".png",
                cv::Mat(16, 24, CV_8UC1, cv::Scalar(10 * i)));
  }
  {
    std::ofstream out(dir + "/f0.png", std::ios::binary | std::ios::trunc);
    std::mt19937 rng(3);
    for (int i = 0; i < 300; ++i) out.put(static_cast<char>(rng()));
  }
  {
    std::fstream f(dir + "/f2.png", std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(8);
    for (int i = 8; i < static_cast<int>(fs::file_size(dir + "/f2.png")); ++i) f.put('\0');
  }
  return dir;
}

TEST(FrameSource, FolderSkipsImagesThatDoNotDecode) {
  auto source = FrameSource::Open(FolderWithDamagedImages());
  cv::Mat frame;
  std::vector<int> indices, values;
  std::vector<double> times;
  while (source->Read(&frame)) {
    indices.push_back(source->frame_index());
    values.push_back(frame.at<uint8_t>(0, 0));
    times.push_back(source->frame_time_s());
  }
  EXPECT_EQ(indices, (std::vector<int>{1, 3, 4, 5}));
  EXPECT_EQ(values, (std::vector<int>{10, 30, 40, 50}));
  EXPECT_EQ(times, (std::vector<double>{1 / 25.0, 3 / 25.0, 4 / 25.0, 5 / 25.0}));
  EXPECT_EQ(source->skipped(), (std::vector<FrameRange>{{0, 0}, {2, 2}}));
  EXPECT_FALSE(source->truncated());
}

TEST(FrameSource, RangeKeepsGapsAndCountsFromFirstFrame) {
  FrameSourceOptions options;
  options.first_frame = 1;
  options.max_frames = 4;  // frames 1..4, of which 2 does not decode
  options.fps = 10;
  auto source = FrameSource::Open(FolderWithDamagedImages(), options);
  cv::Mat frame;
  std::vector<int> indices, values;
  std::vector<double> times;
  while (source->Read(&frame)) {
    indices.push_back(source->frame_index());
    values.push_back(frame.at<uint8_t>(0, 0));
    times.push_back(source->frame_time_s());
  }
  EXPECT_EQ(indices, (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(values, (std::vector<int>{10, 30, 40}));
  ASSERT_EQ(times.size(), 3u);
  EXPECT_NEAR(times[0], 0.0, 1e-12);
  EXPECT_NEAR(times[1], 0.2, 1e-12);
  EXPECT_NEAR(times[2], 0.3, 1e-12);
  EXPECT_EQ(source->skipped(), (std::vector<FrameRange>{{1, 1}}));
}

TEST(FrameSource, FolderOfOnlyDamagedImagesIsAnError) {
  const std::string dir = testing::MakeTempDir();
  for (int i = 0; i < 2; ++i) std::ofstream(dir + "/f" + std::to_string(i) + ".png") << "not a png";
  EXPECT_THAT(ErrorOf([&] { FrameSource::Open(dir); }),
              HasSubstr("none of its 2 image files decodes"));
}

TEST(FrameSource, VideoFramesCarryTheirTimestamps) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/clip.avi";
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20, {64, 48}, false);
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 30; ++i) w.write(cv::Mat(48, 64, CV_8UC1, cv::Scalar(4 * i)));
  }
  auto source = FrameSource::Open(path);
  cv::Mat frame;
  int n = 0;
  while (source->Read(&frame)) {
    EXPECT_EQ(source->frame_index(), n);
    EXPECT_NEAR(source->frame_time_s(), n / 20.0, 1e-6) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 30);
  EXPECT_TRUE(source->skipped().empty());
  EXPECT_EQ(source->timestamps_repaired(), 0);
  EXPECT_FALSE(source->truncated());
}

}  // namespace
}  // namespace aerostack
