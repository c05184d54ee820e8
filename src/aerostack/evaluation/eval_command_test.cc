// End-to-end checks of `aerostack eval` and `aerostack stats` (the binary is
// run as a user would run it).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "aerostack/io/ground_truth.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RunResult RunAerostack(const std::string& dir, const std::string& args) {
  const std::string cmd = std::string("\"") + AEROSTACK_BINARY + "\" " + args + " >" + dir +
                          "/out.txt 2>" + dir + "/err.txt";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(dir + "/out.txt");
  r.err = Slurp(dir + "/err.txt");
  return r;
}

// 6 frames, two cars (10 x 20) and a bicycle on every frame, MOT gt format.
std::string WriteGroundTruth(const std::string& dir) {
  const std::string path = dir + "/gt.txt";
  std::ofstream out(path);
  for (int f = 0; f < 6; ++f) {
    out << FormatMotGroundTruthLine({.frame = f, .id = 1, .box = {10.0 + f, 10, 10, 20}});
    out << FormatMotGroundTruthLine({.frame = f, .id = 2, .box = {60, 30.0 + f, 10, 20}});
    out << FormatMotGroundTruthLine(
        {.frame = f, .id = 3, .box = {100, 100, 4, 8}, .object_class = ObjectClass::kBicycle});
  }
  return path;
}

TEST(EvalCommandTest, GroundTruthAgainstItselfGivesPerfectScores) {
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  const RunResult r =
      RunAerostack(dir, "eval --gt " + gt + " --det " + gt + " --json " + dir + "/r.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("f-score"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/r.json"));
  for (const char* key : {"tp", "fp", "fn", "precision", "recall", "f_score", "n_moda", "n_modp"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["tp"], 12);
  EXPECT_EQ(j["fp"], 0);
  EXPECT_EQ(j["fn"], 0);
  EXPECT_EQ(j["dnc_excused"], 6);  // the bicycle's own boxes, read as detections
  EXPECT_DOUBLE_EQ(j["f_score"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["n_modp"].get<double>(), 1.0);
}

TEST(EvalCommandTest, ShiftedDetectionsGiveClosedFormIouSideBySide) {
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  // Detections shifted by (dx, dy) = (2, 4), written 1-based as MOTChallenge does.
  const std::string det = dir + "/shifted.csv";
  {
    std::ofstream out(det);
    for (int f = 0; f < 6; ++f) {
      out << f + 1 << ",-1," << 12 + f << ",14,10,20,0.9,-1,-1,-1\n";
      out << f + 1 << ",-1,62," << 34 + f << ",10,20,0.9,-1,-1,-1\n";
    }
  }
  const std::string gt1 = dir + "/gt1.txt";  // the same GT, 1-based
  {
    std::ofstream out(gt1);
    for (int f = 0; f < 6; ++f) {
      out << f + 1 << ",1," << 10 + f << ",10,10,20,1,1,1\n";
      out << f + 1 << ",2,60," << 30 + f << ",10,20,1,1,1\n";
    }
  }
  const RunResult r = RunAerostack(dir, "eval --one-based --gt " + gt1 + " --det " + gt1 + " " +
                                            det + " --json " + dir + "/r.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shifted"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/r.json"));
  ASSERT_EQ(j["columns"].size(), 2u);
  const double inter = (10.0 - 2) * (20.0 - 4);
  EXPECT_NEAR(j["columns"][1]["n_modp"].get<double>(), inter / (2 * 200 - inter), 1e-12);
  EXPECT_DOUBLE_EQ(j["columns"][0]["n_modp"].get<double>(), 1.0);
  EXPECT_EQ(j["columns"][1]["tp"], 12);
}

TEST(EvalCommandTest, FrameRangeAndIouFlags) {
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  const RunResult r = RunAerostack(
      dir, "eval --gt " + gt + " --det " + gt + " --frames 2:3 --json " + dir + "/r.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/r.json"));
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["tp"], 4);
}

TEST(EvalCommandTest, MovingKmhScoresOnlyMovingObjects) {
  // Ids 1 and 2 drive at 1 px/frame (27 km/h at 0.3 m/px, 25 Hz); id 4 is
  // parked. The camera is still (identity homographies). The detections
  // find the two driving cars only.
  const std::string dir = testing::MakeTempDir();
  const std::string det = WriteGroundTruth(dir);
  const std::string gt = dir + "/gt_with_parked.txt";
  {
    std::ofstream out(gt);
    out << Slurp(det);
    for (int f = 0; f < 6; ++f) {
      out << FormatMotGroundTruthLine({.frame = f, .id = 4, .box = {200, 200, 10, 20}});
    }
  }
  const std::string H = dir + "/H.txt";
  {
    std::ofstream out(H);
    for (int f = 0; f < 6; ++f) out << f << " 1 0 0 0 1 0 0 0 1\n";
  }
  const RunResult all =
      RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --json " + dir + "/all.json");
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir + "/all.json"))["fn"], 6);

  const RunResult moving =
      RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --homographies " + H +
                            " --moving-kmh 5 --moving-window 4 --json " + dir + "/m.json");
  ASSERT_EQ(moving.exit_code, 0) << moving.err;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/m.json"));
  EXPECT_EQ(j["tp"], 12);
  EXPECT_EQ(j["fn"], 0);
  EXPECT_NE(moving.out.find("6 boxes slower than 5 km/h"), std::string::npos) << moving.out;

  // Faster than both cars: every box is do-not-care.
  const RunResult fast =
      RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --homographies " + H +
                            " --moving-kmh 30 --moving-window 4 --json " + dir + "/f.json");
  ASSERT_EQ(fast.exit_code, 0) << fast.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir + "/f.json"))["tp"], 0);

  const RunResult alone =
      RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --moving-kmh 5");
  EXPECT_EQ(alone.exit_code, 1);
  EXPECT_NE(alone.err.find("--homographies"), std::string::npos) << alone.err;
}

TEST(EvalCommandTest, ScoreSweepAndTwoFoldCheck) {
  // Car 2 is found on every frame with score 10, car 1 on frame f with score
  // f, and a false alarm scores -1 on every frame.
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  const std::string det = dir + "/scored.csv";
  {
    std::ofstream out(det);
    for (int f = 0; f < 6; ++f) {
      out << f << ",-1," << 10 + f << ",10,10,20," << f << ",-1,-1,-1\n";
      out << f << ",-1,60," << 30 + f << ",10,20,10,-1,-1,-1\n";
      out << f << ",-1,300,300,10,20,-1,-1,-1,-1\n";
    }
  }
  const RunResult r =
      RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --score-sweep -1:5:1 " +
                            "--sweep-blocks 2 --target-recall 0.75 --json " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/s.json"));
  ASSERT_EQ(j["score_sweep"].size(), 7u);
  for (const auto& row : j["score_sweep"]) {
    const int t = row["threshold"].get<int>();
    SCOPED_TRACE(t);
    EXPECT_EQ(row["tp"], 6 + std::max(0, 6 - std::max(t, 0)));
    EXPECT_EQ(row["fp"], t <= -1 ? 6 : 0);
  }
  // Blocks of 2 frames: fold 0 = frames 0, 1, 4, 5; fold 1 = frames 2, 3.
  // Fold 0 needs 6 of 8 hits: car 1 on two of {0, 1, 4, 5}, so t = 4; fold 1
  // then finds car 1 on neither frame 2 nor 3 (recall 2/4).
  const auto& folds = j["folds"]["folds"];
  ASSERT_EQ(folds.size(), 2u);
  EXPECT_EQ(folds[0]["threshold"], 4);
  EXPECT_DOUBLE_EQ(folds[0]["held_out"]["recall"].get<double>(), 0.5);
  EXPECT_EQ(folds[1]["threshold"], 3);
  EXPECT_DOUBLE_EQ(folds[1]["held_out"]["recall"].get<double>(), 0.75);
  EXPECT_NE(r.out.find("score threshold sweep"), std::string::npos) << r.out;

  const RunResult two =
      RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --det " + gt + " --score-sweep 0:1:1");
  EXPECT_EQ(two.exit_code, 1);
  EXPECT_NE(two.err.find("exactly one --det"), std::string::npos) << two.err;
  const RunResult bad = RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --score-sweep 1:0:1");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--score-sweep"), std::string::npos) << bad.err;
  const RunResult blocks = RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --sweep-blocks 5");
  EXPECT_EQ(blocks.exit_code, 1);
  EXPECT_NE(blocks.err.find("--sweep-blocks needs --score-sweep"), std::string::npos) << blocks.err;
}

TEST(EvalCommandTest, MergedBySpeedBinsTheMergedBoxes) {
  // One box over both cars on frames 1-4; they move apart at sqrt(2) px/frame
  // (car 1 along x, car 2 along y). With +-2 frames only frames 2 and 3 have
  // both velocities.
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  {
    std::ofstream det(dir + "/det.csv");
    for (int f = 1; f <= 4; ++f) det << f << ",-1,10,15,65,40,1,-1,-1,-1\n";
  }
  const std::string args = "eval --gt " + gt + " --det " + dir + "/det.csv --json " + dir +
                           "/r.json --merged-by-speed 1,2 --merged-speed-window 2";
  const RunResult r = RunAerostack(dir, args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("det: merged detections by relative speed (px/frame, +-2 frames): <1 0, "
                       "1-2 2, >=2 0, unknown 2"),
            std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(Slurp(dir + "/r.json"));
  EXPECT_EQ(j["merged"], 4);
  EXPECT_EQ(j["merged_by_speed"]["counts"], nlohmann::json({0, 2, 0}));
  EXPECT_EQ(j["merged_by_speed"]["unknown"], 2);
  const RunResult bad =
      RunAerostack(dir, "eval --gt " + gt + " --det " + dir + "/det.csv --merged-by-speed 2,1");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("ascending"), std::string::npos) << bad.err;
}

TEST(EvalCommandTest, ErrorsAreOneLineAndNonZero) {
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  const RunResult missing = RunAerostack(dir, "eval --gt " + gt + " --det " + dir + "/nope.csv");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.csv"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;

  const std::string bad = dir + "/bad.csv";
  std::ofstream(bad) << "0,-1,1,2,3,4\n# comment\n1,-1,1,2,x,4\n";
  const RunResult malformed = RunAerostack(dir, "eval --gt " + gt + " --det " + bad);
  EXPECT_EQ(malformed.exit_code, 1);
  EXPECT_NE(malformed.err.find("bad.csv:3"), std::string::npos) << malformed.err;
  EXPECT_EQ(std::count(malformed.err.begin(), malformed.err.end(), '\n'), 1) << malformed.err;

  const RunResult iou = RunAerostack(dir, "eval --gt " + gt + " --det " + gt + " --iou 2");
  EXPECT_EQ(iou.exit_code, 1);
  EXPECT_NE(iou.err.find("iou_threshold"), std::string::npos) << iou.err;
}

// A run on a copy of the clip without frames 2 and 5: its frames 0..3 hold
// the original frames 0, 1, 3, 4, with their times. Scored by time, its boxes
// meet their own frames' boxes (N-MODP 1) and the dropped frames' four boxes
// are misses; scored by number, frames 2 and 3 meet boxes 1 px away.
TEST(EvalCommandTest, FramesByTimeScoresACopyWithDroppedFrames) {
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  const std::string det = dir + "/copy.jsonl";
  {
    std::ofstream out(det);
    int k = 0;
    for (int f : {0, 1, 3, 4}) {
      out << "{\"frame\":" << k++ << ",\"t_s\":" << f / 25.0 << ",\"detections\":["
          << "{\"x\":" << 10 + f << ",\"y\":10,\"w\":10,\"h\":20},"
          << "{\"x\":60,\"y\":" << 30 + f << ",\"w\":10,\"h\":20}]}\n";
    }
  }
  const RunResult by_time = RunAerostack(
      dir, "eval --gt " + gt + " --det " + det + " --frames-by-time --json " + dir + "/t.json");
  ASSERT_EQ(by_time.exit_code, 0) << by_time.err;
  const nlohmann::json t = nlohmann::json::parse(Slurp(dir + "/t.json"));
  EXPECT_EQ(t["tp"], 8);
  EXPECT_EQ(t["fn"], 4);
  EXPECT_EQ(t["fp"], 0);
  EXPECT_DOUBLE_EQ(t["n_modp"].get<double>(), 1.0);
  const RunResult by_number =
      RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --json " + dir + "/n.json");
  ASSERT_EQ(by_number.exit_code, 0) << by_number.err;
  EXPECT_LT(nlohmann::json::parse(Slurp(dir + "/n.json"))["n_modp"].get<double>(), 0.99);

  const RunResult csv = RunAerostack(dir, "eval --gt " + gt + " --det " + gt + " --frames-by-time");
  EXPECT_EQ(csv.exit_code, 1);
  EXPECT_NE(csv.err.find("no time (t_s)"), std::string::npos) << csv.err;
  EXPECT_EQ(std::count(csv.err.begin(), csv.err.end(), '\n'), 1) << csv.err;
}

// The ground truth as a tracker output, with car 2 taking a new id from
// frame 3 on: one ID switch; IDF1 = 2 IDTP / (12 + 12), IDTP = 6 + 3.
TEST(EvalCommandTest, TrackingMetricsWhenBothFilesCarryIds) {
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  const std::string det = dir + "/tracked.csv";
  {
    std::ofstream out(det);
    for (int f = 0; f < 6; ++f) {
      out << f << ",1," << 10 + f << ",10,10,20,1,-1,-1,-1\n";
      out << f << "," << (f < 3 ? 2 : 7) << ",60," << 30 + f << ",10,20,1,-1,-1,-1\n";
    }
  }
  const RunResult r =
      RunAerostack(dir, "eval --gt " + gt + " --det " + det + " --json " + dir + "/r.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("IDF1"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/r.json"))["tracking"];
  EXPECT_EQ(j["id_switches"], 1);
  EXPECT_DOUBLE_EQ(j["idf1"].get<double>(), 18.0 / 24.0);
  EXPECT_DOUBLE_EQ(j["mota"].get<double>(), 1.0 - 1.0 / 12.0);
}

TEST(EvalCommandTest, TrackingNeedsGroundTruthWithUniqueIds) {
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  const std::string simple = dir + "/simple.txt";
  std::ofstream(simple) << "0,10,10,10,20\n1,11,10,10,20\n";
  const RunResult no_ids =
      RunAerostack(dir, "eval --tracking --gt " + simple + " --det " + gt);
  EXPECT_EQ(no_ids.exit_code, 1);
  EXPECT_NE(no_ids.err.find("simple.txt:1: ground-truth box without an object id"),
            std::string::npos)
      << no_ids.err;
  EXPECT_EQ(std::count(no_ids.err.begin(), no_ids.err.end(), '\n'), 1) << no_ids.err;

  const std::string dup = dir + "/dup.txt";
  std::ofstream(dup) << "0,1,10,10,10,20\n0,2,40,10,10,20\n0,1,80,10,10,20\n";
  const RunResult twice = RunAerostack(dir, "eval --gt " + dup + " --det " + gt);
  EXPECT_EQ(twice.exit_code, 1);
  EXPECT_NE(twice.err.find("dup.txt:3: id 1 appears twice in frame 0 (also on line 1)"),
            std::string::npos)
      << twice.err;
}

TEST(StatsCommandTest, CountsObjectsAndBoxesByKind) {
  const std::string dir = testing::MakeTempDir();
  const std::string gt = WriteGroundTruth(dir);
  const RunResult r = RunAerostack(dir, "stats --gt " + gt + " --fps 30 --json " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/s.json"));
  EXPECT_EQ(j["frames"], 6);
  EXPECT_EQ(j["moving_objects"], 3);
  EXPECT_EQ(j["single_detections"], 18);
  EXPECT_EQ(j["moving_vehicles"], 2);
  EXPECT_EQ(j["vehicle_single_detections"], 12);
  EXPECT_EQ(j["dnc_objects"], 1);
  EXPECT_EQ(j["dnc_single_detections"], 6);
  // With no do-not-care classes the bicycle counts as a vehicle.
  const RunResult all =
      RunAerostack(dir, "stats --gt " + gt + " --dnc-class none --json " + dir + "/a.json");
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir + "/a.json"))["moving_vehicles"], 3);
  EXPECT_EQ(RunAerostack(dir, "stats --gt " + gt + " --fps=-1").exit_code, 1);
}

}  // namespace
}  // namespace aerostack
