#include "aerostack/tracking/track_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "aerostack/util/error.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

TEST(TrackFile, WritesPerTrackAndReadsBack) {
  const std::string path = testing::MakeTempDir() + "/tracks.csv";
  TrackSummary a{3, 10, 60, 48, 2.0, 41.5, 47.25, 23.06};
  TrackSummary b{4, 12, 13, 2, 0.04, 0.0, 0.0, 0.0};
  {
    TrackFileWriter w(path);
    w.Write({a});
    // Flushed per finished track: the partial file holds it before Commit.
    std::ifstream partial(path + ".partial");
    std::string header, line;
    std::getline(partial, header);
    std::getline(partial, line);
    EXPECT_EQ(header, kTrackFileHeader);
    EXPECT_EQ(line, "3,10,60,48,2.000,41.50,47.25,23.06");
    w.Write({b});
    w.Commit();
  }
  const std::vector<TrackSummary> read = ReadTrackFile(path);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].id, 3);
  EXPECT_EQ(read[0].frames, 48);
  EXPECT_DOUBLE_EQ(read[0].mean_speed_kmh, 41.5);
  EXPECT_EQ(read[1].last_frame, 13);
}

TEST(TrackFile, BadLineNamesFileAndLine) {
  const std::string path = testing::MakeTempDir() + "/bad.csv";
  std::ofstream(path) << kTrackFileHeader << "\n1,5,3,1,0,0,0,0\n";
  try {
    ReadTrackFile(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aerostack
