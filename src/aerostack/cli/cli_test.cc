// End-to-end tests of the `aerostack` binary: bad input gives one clear
// error line and a non-zero exit, never a crash; good input works. The
// binary's path comes from the AEROSTACK_BINARY environment variable.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "aerostack/tracking/track_file.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct CommandOutput {
  int exit_code = -1;
  std::string out;  // stdout + stderr
};

CommandOutput Aerostack(const std::string& args) {
  const char* bin = std::getenv("AEROSTACK_BINARY");
  EXPECT_NE(bin, nullptr) << "AEROSTACK_BINARY not set (run through ctest)";
  const std::string cmd = std::string(bin) + " " + args + " 2>&1";
  CommandOutput run;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (pipe != nullptr && std::fgets(buf.data(), buf.size(), pipe) != nullptr) run.out += buf.data();
  const int status = pipe != nullptr ? ::pclose(pipe) : -1;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return run;
}

// One error line, exit code 1 (bad input), no internal error / crash.
void ExpectCleanError(const CommandOutput& run, const std::string& fragment) {
  EXPECT_EQ(run.exit_code, 1) << run.out;
  EXPECT_THAT(run.out, HasSubstr("error: "));
  EXPECT_THAT(run.out, HasSubstr(fragment));
  EXPECT_THAT(run.out, Not(HasSubstr("internal")));
  int error_lines = 0;
  std::istringstream lines(run.out);
  for (std::string line; std::getline(lines, line);) error_lines += line.rfind("error: ", 0) == 0;
  EXPECT_EQ(error_lines, 1) << run.out;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir(); }
  std::string dir_;
};

TEST_F(CliTest, ShippedConfigFilesAreValidAndChangeTheDefaults) {
  const char* dir = std::getenv("AEROSTACK_CONFIGS_DIR");
  ASSERT_NE(dir, nullptr) << "AEROSTACK_CONFIGS_DIR not set (run through ctest)";
  const std::string defaults = Aerostack("config --defaults").out;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    const CommandOutput check = Aerostack("config --check " + entry.path().string());
    EXPECT_EQ(check.exit_code, 0) << entry.path() << ": " << check.out;
    EXPECT_NE(check.out, defaults) << entry.path();
  }
  EXPECT_GE(files, 1);
}

TEST_F(CliTest, HelpAndDefaults) {
  const CommandOutput help = Aerostack("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("detect"));
  const CommandOutput config = Aerostack("config --defaults");
  EXPECT_EQ(config.exit_code, 0);
  EXPECT_THAT(config.out, HasSubstr("[stacking]"));
  EXPECT_THAT(config.out, HasSubstr("h_min = 25"));
}

TEST_F(CliTest, MissingAndWrongPaths) {
  ExpectCleanError(Aerostack("detect " + dir_ + "/missing.mp4 --out " + dir_ + "/d.csv"),
                   "no such file");
  ExpectCleanError(Aerostack("detect " + dir_ + " --out " + dir_ + "/d.csv"), "no image");
  ExpectCleanError(Aerostack("detect " + dir_ + "/missing.mp4 --config " + dir_), "config");
}

TEST_F(CliTest, UnwritableOutputFailsBeforeProcessing) {
  cv::imwrite(dir_ + "/f0.png", cv::Mat(64, 64, CV_8UC1, cv::Scalar(100)));
  ExpectCleanError(Aerostack("detect " + dir_ + " --out /nonexistent_dir_q/d.csv"),
                   "does not exist");
  { std::ofstream(dir_ + "/afile") << "x"; }
  ExpectCleanError(Aerostack("detect " + dir_ + " --out " + dir_ + "/afile/d.csv"), "d.csv");
}

TEST_F(CliTest, UnreadableInputNamesThePermissionProblem) {
  cv::imwrite(dir_ + "/f0.png", cv::Mat(64, 64, CV_8UC1, cv::Scalar(100)));
  fs::permissions(dir_ + "/f0.png", fs::perms::none);
  if (::geteuid() == 0) {
    fs::permissions(dir_ + "/f0.png", fs::perms::owner_all);
    GTEST_SKIP() << "running as root: file permissions do not deny reads";
  }
  ExpectCleanError(Aerostack("detect " + dir_ + "/f0.png --out " + dir_ + "/d.csv"),
                   "f0.png: cannot open for reading (Permission denied)");
  ExpectCleanError(Aerostack("detect " + dir_ + " --out " + dir_ + "/d.csv"),
                   "f0.png: cannot open for reading (Permission denied)");
  fs::permissions(dir_ + "/f0.png", fs::perms::owner_all);
}

TEST_F(CliTest, CorruptVideos) {
  { std::ofstream(dir_ + "/empty.mp4"); }
  ExpectCleanError(Aerostack("detect " + dir_ + "/empty.mp4 --out " + dir_ + "/d.csv"), "empty");
  {
    std::ofstream out(dir_ + "/random.mp4", std::ios::binary);
    std::mt19937 rng(3);
    for (int i = 0; i < 200000; ++i) out.put(static_cast<char>(rng()));
  }
  ExpectCleanError(Aerostack("detect " + dir_ + "/random.mp4 --out " + dir_ + "/d.csv"),
                   "random.mp4");
}

TEST_F(CliTest, MixedFolderSizesReportTheFileAndKeepFinishedFrames) {
  for (int i = 0; i < 4; ++i) {
    cv::imwrite(dir_ + "/f" + std::to_string(i) + ".png", cv::Mat(64, 80, CV_8UC1, cv::Scalar(90)));
  }
  cv::imwrite(dir_ + "/f4.png", cv::Mat(32, 32, CV_8UC1, cv::Scalar(90)));
  const CommandOutput run = Aerostack("detect " + dir_ + " --out " + dir_ + "/out/d.csv");
  EXPECT_EQ(run.exit_code, 1) << run.out;  // out/ does not exist
  fs::create_directories(dir_ + "/out");
  const CommandOutput run2 = Aerostack("detect " + dir_ + " --no-progress --out " + dir_ + "/out/d.csv");
  ExpectCleanError(run2, "f4.png");
  EXPECT_TRUE(fs::exists(dir_ + "/out/d.csv")) << "finished frames must be kept";
}

TEST_F(CliTest, BadConfigAndFlagsNameTheKey) {
  cv::imwrite(dir_ + "/f0.png", cv::Mat(64, 64, CV_8UC1, cv::Scalar(100)));
  { std::ofstream(dir_ + "/c.toml") << "[stacking]\nh_minn = 3\n"; }
  ExpectCleanError(Aerostack("detect " + dir_ + " --config " + dir_ + "/c.toml"), "stacking.h_minn");
  { std::ofstream(dir_ + "/c2.toml") << "[segmentation]\nquantile = 1.5\n"; }
  ExpectCleanError(Aerostack("detect " + dir_ + " --config " + dir_ + "/c2.toml"),
                   "segmentation.quantile");
  { std::ofstream(dir_ + "/c3.toml") << "[stacking]\nh_min = \"many\"\n"; }
  ExpectCleanError(Aerostack("detect " + dir_ + " --config " + dir_ + "/c3.toml"), "stacking.h_min");
  ExpectCleanError(Aerostack("detect " + dir_ + " --gsd -0.3"), "gsd");
  ExpectCleanError(Aerostack("detect " + dir_ + " --hmin 80 --height 50"), "h_min");
  ExpectCleanError(Aerostack("detect " + dir_ + " --method magic"), "pipeline.method");
  ExpectCleanError(Aerostack("detect " + dir_ + " --set stacking.nope=1"), "stacking.nope");
  // One key per setting: the stacking mode is pipeline.stacking only, and
  // the two frame rates may not disagree.
  ExpectCleanError(Aerostack("detect " + dir_ + " --set stacking.arrangement=mean"),
                   "stacking.arrangement");
  ExpectCleanError(Aerostack("detect " + dir_ + " --set input.fps=30"), "input.fps");
  EXPECT_EQ(Aerostack("detect " + dir_ + " --set input.fps=30 --set pipeline.fps=30").exit_code, 0);
}

TEST_F(CliTest, MalformedGroundTruthNamesFileAndLine) {
  cv::imwrite(dir_ + "/f0.png", cv::Mat(64, 64, CV_8UC1, cv::Scalar(100)));
  { std::ofstream(dir_ + "/gt.txt") << "0,1,2,3,4,5,1,1,1\n0,1,two,3,4,5,1,1,1\n"; }
  ExpectCleanError(Aerostack("detect " + dir_ + " --gt " + dir_ + "/gt.txt"), "gt.txt:2");
  ExpectCleanError(Aerostack("eval --gt " + dir_ + "/gt.txt --det " + dir_ + "/gt.txt"),
                   "gt.txt:2");
}

TEST_F(CliTest, TinyHugeOneFrameAndColourInputsRun) {
  // 32x32 frames (smaller than the stack area), 16-bit colour, one frame.
  fs::create_directories(dir_ + "/tiny");
  for (int i = 0; i < 3; ++i) {
    cv::imwrite(dir_ + "/tiny/" + std::to_string(i) + ".png", cv::Mat(32, 32, CV_16UC3, cv::Scalar::all(3000 * i)));
  }
  CommandOutput run = Aerostack("detect " + dir_ + "/tiny --no-progress --out " + dir_ + "/tiny.csv");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_TRUE(fs::exists(dir_ + "/tiny.csv"));
  fs::create_directories(dir_ + "/one");
  cv::Mat noise(120, 160, CV_8UC1);
  cv::randu(noise, 0, 255);
  cv::imwrite(dir_ + "/one/0.png", noise);
  run = Aerostack("detect " + dir_ + "/one --no-progress --out " + dir_ + "/one.csv");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_THAT(run.out, HasSubstr("frames 1"));
  // A 1-frame video file.
  {
    cv::VideoWriter w(dir_ + "/one.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                      {160, 120}, false);
    ASSERT_TRUE(w.isOpened());
    w.write(noise);
  }
  run = Aerostack("detect " + dir_ + "/one.avi --no-progress --out " + dir_ + "/one_video.csv");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_THAT(run.out, HasSubstr("frames 1"));
  // 8K frames: two frames of 7680x4320.
  fs::create_directories(dir_ + "/huge");
  cv::Mat big(4320, 7680, CV_8UC1);
  cv::randu(big, 0, 255);
  cv::imwrite(dir_ + "/huge/0.png", big);
  cv::imwrite(dir_ + "/huge/1.png", big);
  run = Aerostack("detect " + dir_ + "/huge --no-progress --out " + dir_ + "/huge.csv");
  EXPECT_EQ(run.exit_code, 0) << run.out;
}

TEST_F(CliTest, SimulateDetectEvalRoundTrip) {
  CommandOutput sim = Aerostack("simulate --preset calm --frames 40 --seed 2 --size 640x360 --out " + dir_ + "/sim");
  ASSERT_EQ(sim.exit_code, 0) << sim.out;
  CommandOutput det = Aerostack("detect " + dir_ + "/sim --no-progress --out " + dir_ + "/d.csv --json " + dir_ +
                      "/d.jsonl");
  ASSERT_EQ(det.exit_code, 0) << det.out;
  EXPECT_THAT(det.out, HasSubstr("f-score"));  // ground truth found beside the frames
  // Ground truth beyond the processed frames is not scored as misses.
  CommandOutput shorter = Aerostack("detect " + dir_ + "/sim --no-progress --max-frames 20");
  EXPECT_EQ(shorter.exit_code, 0) << shorter.out;
  EXPECT_THAT(shorter.out, HasSubstr("only frames 0..19 were processed"));
  EXPECT_THAT(shorter.out, HasSubstr("frames                 20"));
  CommandOutput self = Aerostack("eval --gt " + dir_ + "/sim/gt_moving.txt --det " + dir_ + "/sim/gt_moving.txt");
  EXPECT_EQ(self.exit_code, 0) << self.out;
  CommandOutput eval = Aerostack("eval --gt " + dir_ + "/sim/gt_moving.txt --det " + dir_ + "/d.csv --json " +
                       dir_ + "/m.json");
  EXPECT_EQ(eval.exit_code, 0) << eval.out;
  std::ifstream json(dir_ + "/m.json");
  std::stringstream ss;
  ss << json.rdbuf();
  for (const char* key : {"\"tp\"", "\"fp\"", "\"fn\"", "\"precision\"", "\"recall\"",
                          "\"f_score\"", "\"n_moda\"", "\"n_modp\"", "\"merged\""}) {
    EXPECT_THAT(ss.str(), HasSubstr(key));
  }
  EXPECT_THAT(eval.out, HasSubstr("merged"));
}

TEST_F(CliTest, TrackTakesFrameTimesFromTheJsonLines) {
  ASSERT_EQ(Aerostack("simulate --preset calm --frames 80 --seed 1 --size 640x360 --out " + dir_ +
                      "/sim").exit_code, 0);
  const CommandOutput det = Aerostack("detect " + dir_ + "/sim --method detector --no-progress --out " +
                                      dir_ + "/d.csv --json " + dir_ + "/d.jsonl --write-homographies " +
                                      dir_ + "/H.txt");
  ASSERT_EQ(det.exit_code, 0) << det.out;
  // The same detections with every timestamp doubled: the clip at half the
  // frame rate.
  {
    std::ifstream in(dir_ + "/d.jsonl");
    std::ofstream out(dir_ + "/slow.jsonl");
    for (std::string line; std::getline(in, line);) {
      const size_t key = line.find("\"t_s\":");
      ASSERT_NE(key, std::string::npos) << line;
      const size_t begin = key + 6, end = line.find_first_of(",}", begin);
      const double t = std::stod(line.substr(begin, end - begin));
      out << line.substr(0, begin) << 2 * t << line.substr(end) << "\n";
    }
  }
  const std::string common = " --homographies " + dir_ + "/H.txt --gsd 0.3 --fps 25 --out ";
  const CommandOutput normal = Aerostack("track --det " + dir_ + "/d.jsonl" + common + dir_ +
                                         "/t1.csv --tracks " + dir_ + "/t1_tracks.csv");
  ASSERT_EQ(normal.exit_code, 0) << normal.out;
  EXPECT_THAT(normal.out, HasSubstr("times from t_s"));
  const CommandOutput slow = Aerostack("track --det " + dir_ + "/slow.jsonl" + common + dir_ +
                                       "/t2.csv --tracks " + dir_ + "/t2_tracks.csv");
  ASSERT_EQ(slow.exit_code, 0) << slow.out;
  std::map<int, TrackSummary> slow_tracks;
  for (const TrackSummary& t : ReadTrackFile(dir_ + "/t2_tracks.csv")) slow_tracks[t.id] = t;
  const std::vector<TrackSummary> fast_tracks = ReadTrackFile(dir_ + "/t1_tracks.csv");
  ASSERT_GE(fast_tracks.size(), 2u);
  ASSERT_EQ(fast_tracks.size(), slow_tracks.size());
  for (const TrackSummary& fast : fast_tracks) {
    ASSERT_TRUE(slow_tracks.count(fast.id)) << "track " << fast.id;
    const TrackSummary& s = slow_tracks.at(fast.id);
    // Twice the time for the same path: twice the duration, about half the
    // speed (the Kalman filter's noise per step is not scaled exactly).
    EXPECT_NEAR(s.duration_s, 2 * fast.duration_s, 0.01) << "track " << fast.id;
    if (fast.mean_speed_kmh > 5) {
      EXPECT_NEAR(s.mean_speed_kmh / fast.mean_speed_kmh, 0.5, 0.1) << "track " << fast.id;
    }
  }
  // Timestamps that go backwards are bad input.
  {
    std::ofstream out(dir_ + "/back.jsonl");
    out << "{\"frame\":0,\"t_s\":0.0,\"detections\":[]}\n{\"frame\":1,\"t_s\":0.5,\"detections\":[]}\n"
        << "{\"frame\":2,\"t_s\":0.2,\"detections\":[]}\n";
  }
  ExpectCleanError(Aerostack("track --det " + dir_ + "/back.jsonl" + common + dir_ + "/t3.csv"),
                   "does not follow");
}

TEST_F(CliTest, ExperimentRunsResumesAndPrintsItsTable) {
  const std::string toml = dir_ + "/e.toml";
  std::ofstream(toml) << "output_dir = \"" << dir_ << "/out\"\nthreads = 1\n"
                      << "[[sequence]]\npreset = \"urban\"\nframes = 30\nseed = 1\n"
                      << "width = 320\nheight = 240\n"
                      << "[grid]\n\"pipeline.stacking\" = [\"off\", \"median\"]\n"
                      << "[[table]]\nrows = \"preset\"\ncolumns = \"pipeline.stacking\"\n"
                      << "baseline = \"pipeline.stacking=off\"\n";
  ExpectCleanError(Aerostack("experiment " + toml + " --table"), "no results file");
  const CommandOutput run = Aerostack("experiment " + toml);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_THAT(run.out, HasSubstr("cells 2: 2 run now"));
  EXPECT_THAT(run.out, HasSubstr("| preset | sequences | off | median |"));
  EXPECT_THAT(run.out, HasSubstr("| urban | 1 | "));
  EXPECT_THAT(run.out, HasSubstr("/1) |"));  // median compared with off on the one sequence
  const CommandOutput table = Aerostack("experiment " + toml + " --table");
  EXPECT_EQ(table.exit_code, 0) << table.out;
  EXPECT_THAT(table.out, Not(HasSubstr("cells")));
  const size_t start = run.out.find("| preset");
  ASSERT_NE(start, std::string::npos);
  EXPECT_THAT(table.out, HasSubstr(run.out.substr(start, run.out.find('\n', start) - start)));
  EXPECT_THAT(Aerostack("experiment " + toml).out, HasSubstr("0 run now, 2 already done"));
}

TEST_F(CliTest, SigintKeepsEveryFinishedFrame) {
  CommandOutput sim = Aerostack("simulate --preset urban --frames 120 --seed 3 --size 640x360 --out " + dir_ + "/sim");
  ASSERT_EQ(sim.exit_code, 0) << sim.out;
  const char* bin = std::getenv("AEROSTACK_BINARY");
  ASSERT_NE(bin, nullptr);
  const std::string csv = dir_ + "/d.csv";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(bin, bin, "detect", (dir_ + "/sim").c_str(), "--no-progress", "--out", csv.c_str(),
            "--json", (dir_ + "/d.jsonl").c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until some frames are written, then interrupt.
  for (int i = 0; i < 300 && !fs::exists(dir_ + "/d.jsonl.partial"); ++i) ::usleep(20000);
  ::usleep(700000);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  const int code = WEXITSTATUS(status);
  EXPECT_TRUE(code == 130 || code == 0) << code;
  ASSERT_TRUE(fs::exists(dir_ + "/d.jsonl")) << "outputs must be committed on SIGINT";
  std::ifstream in(dir_ + "/d.jsonl");
  int lines = 0, expected_frame = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    EXPECT_THAT(line, HasSubstr("\"frame\":" + std::to_string(expected_frame++)));
  }
  EXPECT_GT(lines, 0);
  if (code == 130) {
    EXPECT_LT(lines, 120);
  }
}

}  // namespace
}  // namespace aerostack
