#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "aerostack/io/detections.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/io/homography_io.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

using ::testing::HasSubstr;

TEST(TextFields, ParseFrameSizeTakesOnlyWidthXHeight) {
  int w = 7, h = 9;
  EXPECT_TRUE(ParseFrameSize("1920x1080", &w, &h));
  EXPECT_EQ(w, 1920);
  EXPECT_EQ(h, 1080);
  EXPECT_TRUE(ParseFrameSize("32X24", &w, &h));
  EXPECT_EQ(w, 32);
  EXPECT_EQ(h, 24);
  for (const char* bad : {"", "1920", "x1080", "1920x", "1920x1080x3", "-5x10", "0x10", "10x0",
                          "19 20x1080", "1920x1080 ", "1e3x10", "9999999x10"}) {
    w = 7;
    h = 9;
    EXPECT_FALSE(ParseFrameSize(bad, &w, &h)) << bad;
    EXPECT_EQ(w, 7) << bad;
    EXPECT_EQ(h, 9) << bad;
  }
}

TEST(GroundTruth, ParsesMotAndSimpleForms) {
  const GroundTruth gt = ParseGroundTruth(
      "# comment\n0,7,10,20,30,40,1,1,0.5\n1,8,1,2,3,4,0,1,1\n2,9,1,2,3,4,1,5,1\n\n", "gt.txt");
  ASSERT_EQ(gt.objects.size(), 3u);
  EXPECT_EQ(gt.objects[0].id, 7);
  EXPECT_EQ(gt.objects[0].box, (Box{10, 20, 30, 40}));
  EXPECT_TRUE(gt.objects[0].consider);
  EXPECT_DOUBLE_EQ(gt.objects[0].visibility, 0.5);
  EXPECT_FALSE(gt.objects[1].consider);                 // consider flag 0
  EXPECT_FALSE(gt.objects[2].consider);                 // motorcycle is do-not-care
  EXPECT_EQ(gt.objects[2].object_class, ObjectClass::kMotorcycle);

  const GroundTruth simple = ParseGroundTruth("5,1.5,2,3,4\n6 1 2 3 4\n", "s.txt");
  ASSERT_EQ(simple.objects.size(), 2u);
  EXPECT_EQ(simple.objects[1].frame, 6);
  EXPECT_EQ(simple.objects[0].box, (Box{1.5, 2, 3, 4}));

  GroundTruthReadOptions one;
  one.one_based = true;
  EXPECT_EQ(ParseGroundTruth("1,1,2,3,4\n", "s", one).objects[0].frame, 0);
}

TEST(GroundTruth, NegativeSizesAreNormalised) {
  const GroundTruth gt = ParseGroundTruth("0,1,10,10,-4,-6,1,1,1\n", "g");
  EXPECT_EQ(gt.objects[0].box, (Box{6, 4, 4, 6}));
}

TEST(GroundTruth, MalformedLinesNameFileAndLine) {
  try {
    ParseGroundTruth("0,1,2,3,4\n0,1,x,3,4\n", "bad.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.txt:2"));
  }
  EXPECT_THROW(ParseGroundTruth("0,1,2\n", "f"), Error);
  EXPECT_THROW(ParseGroundTruth("-1,1,2,3,4\n", "f"), Error);
  EXPECT_THROW(ParseGroundTruth("0,1,2,3,nan\n", "f"), Error);
  EXPECT_THROW(ReadGroundTruth("/nonexistent/gt.txt"), Error);
  // Found by fuzz_ground_truth: numbers outside the int range were cast (UB).
  EXPECT_THROW(ParseGroundTruth("1e10,1,2,3,4\n", "f"), Error);
  EXPECT_THROW(ParseGroundTruth("0,-9e18,2,3,4,5\n", "f"), Error);
  EXPECT_THROW(ParseGroundTruth("2.5,1,2,3,4\n", "f"), Error);
  GroundTruthReadOptions one;
  one.one_based = true;
  EXPECT_THROW(ParseGroundTruth("0,1,2,3,4\n", "f", one), Error);
}

Detection MakeDetection(Box box, double score) {
  Detection d;
  d.box = box;
  d.score = score;
  return d;
}

TEST(Detections, MotCsvRoundTripAndOneBased) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/d.csv";
  {
    auto w = MakeMotCsvWriter(path, /*one_based_frames=*/true);
    w->WriteFrame(0, {MakeDetection({1, 2, 3, 4}, 0.5)});
    w->WriteFrame(3, {MakeDetection({5, 6, 7, 8}, 0.25), MakeDetection({9, 10, 11, 12}, 1.0)});
    w->Commit();
  }
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "1,-1,1.00,2.00,3.00,4.00,0.5000,-1,-1,-1");
  const auto frames = ReadMotDetections(path, /*one_based_frames=*/true);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].frame, 3);
  ASSERT_EQ(frames[1].detections.size(), 2u);
  EXPECT_EQ(frames[1].detections[1].box, (Box{9, 10, 11, 12}));
  EXPECT_DOUBLE_EQ(frames[1].detections[0].score, 0.25);
}

TEST(Detections, JsonLinesOneObjectPerFrame) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/d.jsonl";
  auto w = MakeJsonLinesWriter(path);
  Detection d{Box{1, 2, 3, 4}, 0.9, "segmentation", "stack", 4};
  w->WriteFrame(0, {d});
  w->WriteFrame(1, {});
  w->Commit();
  std::ifstream in(path);
  std::string l0, l1;
  std::getline(in, l0);
  std::getline(in, l1);
  EXPECT_THAT(l0, HasSubstr("\"frame\":0"));
  EXPECT_THAT(l0, HasSubstr("\"source\":\"stack\""));
  EXPECT_THAT(l0, HasSubstr("\"stack_id\":4"));
  EXPECT_EQ(l1, "{\"detections\":[],\"frame\":1}");
}

TEST(Detections, JsonLinesCarryTheFrameTimeInMicroseconds) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/t.jsonl";
  auto w = MakeJsonLinesWriter(path);
  w->WriteFrame(0, {}, 0.0);
  w->WriteFrame(3, {}, 0.1200000004);   // 120 ms, float noise below 1 us dropped
  w->WriteFrame(4, {}, 43.8812345678);  // rounded to the microsecond
  w->Commit();
  std::ifstream in(path);
  std::string l0, l1, l2;
  std::getline(in, l0);
  std::getline(in, l1);
  std::getline(in, l2);
  EXPECT_EQ(l0, "{\"detections\":[],\"frame\":0,\"t_s\":0.0}");
  EXPECT_EQ(l1, "{\"detections\":[],\"frame\":3,\"t_s\":0.12}");
  EXPECT_EQ(l2, "{\"detections\":[],\"frame\":4,\"t_s\":43.881235}");
}

TEST(Homographies, RoundTrip) {
  const std::string dir = testing::MakeTempDir();
  const Homography H(1.01, 0.02, 3.5, -0.01, 0.99, -2.25, 1e-6, -2e-6, 1);
  {
    std::ofstream out(dir + "/h.txt");
    out << FormatHomographyLine(0, Homography::eye()) << FormatHomographyLine(1, H);
  }
  const auto hs = ReadHomographies(dir + "/h.txt");
  ASSERT_EQ(hs.size(), 2u);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(hs.at(1).val[i], H.val[i], 1e-12);
  {
    std::ofstream out(dir + "/bad.txt");
    out << "0 1 0 0\n";
  }
  EXPECT_THROW(ReadHomographies(dir + "/bad.txt"), Error);
}

}  // namespace
}  // namespace aerostack
