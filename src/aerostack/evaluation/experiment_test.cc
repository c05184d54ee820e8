// Experiment parsing, cell expansion, the resumable results store and the
// parallel runner, driven by a fake cell function whose metrics are a known
// function of the grid values.
#include "aerostack/evaluation/experiment.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>

#include "aerostack/evaluation/experiment_runner.h"
#include "aerostack/evaluation/results_store.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"
#include "aerostack/util/stop_signal.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

const char* kFig11b = R"toml(
output_dir = "out/fig11b"
threads = 3

[fixed]
detection.method = "segmentation"

[[sequence]]
preset = "urban"
frames = 120
seed = 4
width = 640
height = 360

[[sequence]]
name = "egtest01"
input = "video.mp4"
gt = "gt.txt"
one_based = true

[grid]
stacking.h_min = [10, 25, 50, 100, 250]
stacking.arrangement = ["accumulation", "mean", "median"]

[[plot]]
x = "stacking.h_min"
series = "stacking.arrangement"
title = "Fig. 11(b)"
)toml";

TEST(ExperimentTest, ParsesSequencesGridAndPlots) {
  const Experiment e = ParseExperiment(kFig11b, "fig11b.toml");
  EXPECT_EQ(e.output_dir, "out/fig11b");
  EXPECT_EQ(e.threads, 3);
  ASSERT_EQ(e.fixed.size(), 1u);
  EXPECT_EQ(e.fixed[0], (Assignment{"detection.method", "segmentation"}));
  ASSERT_EQ(e.sequences.size(), 2u);
  const SequenceSpec& sim = e.sequences[0];
  EXPECT_EQ(sim.kind, SequenceSpec::Kind::kSimulated);
  EXPECT_EQ(sim.name, "urban-4");
  EXPECT_EQ(sim.simulation, (std::vector<Assignment>{{"simulation.preset", "urban"},
                                                     {"simulation.frames", "120"},
                                                     {"simulation.seed", "4"},
                                                     {"simulation.width", "640"},
                                                     {"simulation.height", "360"}}));
  const SequenceSpec& files = e.sequences[1];
  EXPECT_EQ(files.kind, SequenceSpec::Kind::kFiles);
  EXPECT_EQ(files.input, "video.mp4");
  EXPECT_EQ(files.gt, "gt.txt");
  EXPECT_TRUE(files.one_based);
  // Axes in file order (toml++ itself sorts keys alphabetically).
  ASSERT_EQ(e.AxisNames(), (std::vector<std::string>{"stacking.h_min", "stacking.arrangement"}));
  EXPECT_EQ(e.axes[0].values[1].label, "25");
  EXPECT_EQ(e.axes[0].values[1].x, 25.0);
  EXPECT_TRUE(std::isnan(e.axes[1].values[0].x));
  ASSERT_EQ(e.plots.size(), 1u);
  EXPECT_EQ(e.plots[0].series, (std::vector<std::string>{"stacking.arrangement"}));
  EXPECT_EQ(e.plots[0].metric, "f_score");
}

TEST(ExperimentTest, CellsExpandInDeterministicOrder) {
  const Experiment e = ParseExperiment(kFig11b, "fig11b.toml");
  const std::vector<Cell> cells = e.Cells();
  ASSERT_EQ(cells.size(), 2u * 5 * 3);
  EXPECT_EQ(cells[0].key, "urban-4|stacking.h_min=10|stacking.arrangement=accumulation");
  EXPECT_EQ(cells[1].key, "urban-4|stacking.h_min=10|stacking.arrangement=mean");
  EXPECT_EQ(cells[3].key, "urban-4|stacking.h_min=25|stacking.arrangement=accumulation");
  EXPECT_EQ(cells[15].key, "egtest01|stacking.h_min=10|stacking.arrangement=accumulation");
  EXPECT_EQ(cells[29].key, "egtest01|stacking.h_min=250|stacking.arrangement=median");
  EXPECT_EQ(cells[4].assignments, (std::vector<Assignment>{{"detection.method", "segmentation"},
                                                           {"stacking.h_min", "25"},
                                                           {"stacking.arrangement", "mean"}}));
  std::set<std::string> keys;
  for (const Cell& c : cells) {
    EXPECT_EQ(c.index, static_cast<int>(keys.size()));
    keys.insert(c.key);
  }
  EXPECT_EQ(keys.size(), cells.size());
  EXPECT_EQ(ParseExperiment(kFig11b, "again.toml").Cells()[17].key, cells[17].key);
}

TEST(ExperimentTest, CompoundAxesForNamedAreaSizes) {
  const Experiment e = ParseExperiment(R"toml(
output_dir = "o"
[[sequence]]
preset = "dense"
[grid]
stacking.arrangement = ["mean", "median"]
area = [
  { name = "50x150", x = 7500, group = "1:3", stacking.area_width = 50, stacking.area_length = 150 },
  { stacking.area_width = 60, stacking.area_length = 120 },
]
)toml",
                                       "areas.toml");
  ASSERT_EQ(e.axes.size(), 2u);
  const GridAxis& area = e.axes[1];
  EXPECT_EQ(area.name, "area");
  EXPECT_EQ(area.values[0].label, "50x150");
  EXPECT_EQ(area.values[0].x, 7500.0);
  EXPECT_EQ(area.values[0].group, "1:3");
  EXPECT_EQ(area.values[0].assignments, (std::vector<Assignment>{{"stacking.area_width", "50"},
                                                                 {"stacking.area_length", "150"}}));
  EXPECT_EQ(area.values[1].label, "stacking.area_width=60 stacking.area_length=120");
  // Default plot: first axis against f_score, one line per second-axis value.
  ASSERT_EQ(e.plots.size(), 1u);
  EXPECT_EQ(e.plots[0].x, "stacking.arrangement");
  EXPECT_EQ(e.Cells().size(), 4u);
  EXPECT_EQ(e.Cells()[1].assignments.size(), 3u);
}

void ExpectErrorMentioning(const std::string& text, const std::string& needle) {
  try {
    ParseExperiment(text, "bad.toml");
    ADD_FAILURE() << "no error for: " << text;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

TEST(ExperimentTest, BadFilesFailWithOneLineNamingTheProblem) {
  const std::string seq = "output_dir = \"o\"\n[[sequence]]\npreset = \"urban\"\n";
  ExpectErrorMentioning("[[sequence]]\npreset = \"urban\"\n", "output_dir is required");
  ExpectErrorMentioning("output_dir = \"o\"\n", "[[sequence]]");
  ExpectErrorMentioning(seq + "[grid]\nstacking.h_min = 10\n", "bad.toml:5");
  ExpectErrorMentioning(seq + "[grid]\nstacking.h_min = []\n", "no values");
  ExpectErrorMentioning(seq + "[grid]\nh_min = [1, 2]\n", "section.key");
  ExpectErrorMentioning(seq + "[grid]\nstacking.h_min = [1, 1]\n", "twice");
  ExpectErrorMentioning(seq + "[grid]\nstacking.h_min = [1, 2]\n[[plot]]\nx = \"h\"\n",
                        "no grid axis");
  ExpectErrorMentioning(seq +
                            "[grid]\nstacking.h_min = [1, 2]\n[[plot]]\nx = "
                            "\"stacking.h_min\"\nmetric = \"mota\"\n",
                        "unknown plot metric");
  ExpectErrorMentioning("bogus = 1\n" + seq, "bad.toml:1");
  ExpectErrorMentioning("output_dir = \"o\"\n[[sequence]]\ninput = \"v.mp4\"\n", "input and gt");
  ExpectErrorMentioning("output_dir = \"o\"\n[[sequence]]\ninput = \"v\"\ngt = \"g\"\nfps = 3\n",
                        "unknown key \"fps\"");
  ExpectErrorMentioning(seq + "[[sequence]]\npreset = \"urban\"\n", "two sequences");
  ExpectErrorMentioning("output_dir = [\n", "invalid TOML");
}

// Scratch option structs standing in for the pipeline's.
struct FakeStackingOptions {
  static constexpr const char* kSection = "stacking";
  int h_min = 25;
  std::string arrangement = "median";
  void DescribeFields(OptionSet* set) {
    set->Add("h_min", &h_min, "minimum stack height", Range{1, 1000});
    set->Add("arrangement", &arrangement, "stack arrangement");
  }
};

TEST(ExperimentTest, ValidationAppliesEveryAssignment) {
  FakeStackingOptions stacking;
  OptionSet set(FakeStackingOptions::kSection);
  stacking.DescribeFields(&set);
  const std::string seq =
      "output_dir = \"o\"\n[[sequence]]\nname = \"s\"\ninput = \"v\"\ngt = \"g\"\n";
  EXPECT_NO_THROW(ValidateExperiment(
      ParseExperiment(seq + "[grid]\nstacking.h_min = [10, 250]\n", "ok.toml"), {&set}));
  try {
    ValidateExperiment(ParseExperiment(seq + "[grid]\nstacking.h_min = [10, 5000]\n", "x.toml"),
                       {&set});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("stacking.h_min"), std::string::npos) << e.what();
  }
  EXPECT_THROW(
      ValidateExperiment(ParseExperiment(seq + "[grid]\nstacking.hmin = [10]\n", "y.toml"), {&set}),
      Error);
}

// The fake pipeline: TP/FP/FN are a known function of the grid values.
EvaluationResult FakeResult(const Cell& cell) {
  const long long h = std::stoll(cell.labels[0]);
  const long long a = static_cast<long long>(cell.value_index[1]);
  const long long seq = cell.sequence;
  EvaluationResult r;
  r.tp = 100 + h + 10 * a + seq;
  r.fp = 5 + a;
  r.fn = 1 + h % 7;
  r.precision = Precision(r.tp, r.fp);
  r.recall = Recall(r.tp, r.fn);
  r.f_score = FScore(r.precision, r.recall);
  r.n_moda = NModa(r.tp, r.fp, r.fn);
  r.n_modp = 0.5 + 0.001 * h;
  r.merged = seq + a;
  return r;
}

// Runs the cells on one thread with fake results, counting the calls.
RunSummary RunCounting(const std::vector<Cell>& cells, ResultsStore* store, int* calls) {
  return RunCells(
      {.threads = 1, .progress = false}, cells,
      [calls](const Cell& c) {
        ++*calls;
        return FakeResult(c);
      },
      store);
}

TEST(ExperimentRunnerTest, RunsAllCellsInParallelAndStoresOneRowEach) {
  const Experiment e = ParseExperiment(kFig11b, "fig11b.toml");
  const std::vector<Cell> cells = e.Cells();
  const std::string path = testing::MakeTempDir() + "/results.csv";
  std::atomic<int> calls{0};
  std::mutex mutex;
  std::set<size_t> thread_ids;  // hashes: std::thread::id has no usable <=> in GCC 12
  {
    ResultsStore store(path, e.AxisNames());
    const RunSummary s = RunCells(
        {.threads = 3, .progress = false}, cells,
        [&](const Cell& c) {
          ++calls;
          std::lock_guard<std::mutex> lock(mutex);
          thread_ids.insert(std::hash<std::thread::id>{}(std::this_thread::get_id()));
          return FakeResult(c);
        },
        &store);
    EXPECT_EQ(s.total, 30);
    EXPECT_EQ(s.finished, 30);
    EXPECT_EQ(s.skipped, 0);
    EXPECT_EQ(s.failed, 0);
  }
  EXPECT_EQ(calls.load(), 30);
  EXPECT_GE(thread_ids.size(), 1u);
  // Read back: every cell once, values as the fake function made them.
  ResultsStore reopened(path, e.AxisNames());
  const std::vector<StoredRow> rows = reopened.Rows();
  ASSERT_EQ(rows.size(), 30u);
  std::map<std::string, const Cell*> by_key;
  for (const Cell& c : cells) by_key[c.key] = &c;
  for (const StoredRow& row : rows) {
    ASSERT_TRUE(by_key.count(row.cell)) << row.cell;
    const Cell& c = *by_key[row.cell];
    const EvaluationResult expected = FakeResult(c);
    EXPECT_EQ(row.sequence, c.sequence_name);
    EXPECT_EQ(row.labels, c.labels);
    EXPECT_EQ(row.metrics.at("tp"), expected.tp);
    EXPECT_EQ(row.metrics.at("fp"), expected.fp);
    EXPECT_EQ(row.metrics.at("fn"), expected.fn);
    EXPECT_NEAR(row.metrics.at("f_score"), expected.f_score, 1e-6);
    EXPECT_NEAR(row.metrics.at("n_modp"), expected.n_modp, 1e-6);
    EXPECT_EQ(row.metrics.at("merged"), expected.merged);
    EXPECT_EQ(row.metrics.at("split"), expected.split);
    EXPECT_EQ(row.metrics.at("frames"), expected.frames);
    EXPECT_GE(row.metrics.at("seconds"), 0.0);
  }
  const std::string text = ReadTextFile(path, "results");
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "cell,sequence,stacking.h_min,stacking.arrangement,tp,fp,fn,precision,recall,f_score,"
            "n_moda,n_modp,merged,split,border_fp,frames,boxes_per_frame,seconds");
}

TEST(ExperimentRunnerTest, ResumeSkipsFinishedCellsAndRetriesFailures) {
  const Experiment e = ParseExperiment(kFig11b, "fig11b.toml");
  const std::vector<Cell> cells = e.Cells();
  const std::string path = testing::MakeTempDir() + "/results.csv";
  std::set<std::string> failing;
  for (int i : {4, 11, 23}) failing.insert(cells[i].key);
  {
    ResultsStore store(path, e.AxisNames());
    const RunSummary s = RunCells(
        {.threads = 2, .progress = false}, cells,
        [&](const Cell& c) {
          if (failing.count(c.key)) throw Error("simulated failure");
          return FakeResult(c);
        },
        &store);
    EXPECT_EQ(s.finished, 27);
    EXPECT_EQ(s.failed, 3);
    ASSERT_EQ(s.failures.size(), 3u);
    EXPECT_NE(s.failures[0].find("simulated failure"), std::string::npos);
  }
  // Simulate an interruption in the middle of writing a row.
  { std::ofstream(path, std::ios::app) << "urban-4|stacking.h_min=10|stacking.arr"; }
  std::set<std::string> rerun;
  ResultsStore store(path, e.AxisNames());
  const RunSummary s = RunCells(
      {.threads = 2, .progress = false}, cells,
      [&](const Cell& c) {
        static std::mutex m;
        std::lock_guard<std::mutex> lock(m);
        rerun.insert(c.key);
        return FakeResult(c);
      },
      &store);
  EXPECT_EQ(s.skipped, 27);
  EXPECT_EQ(s.finished, 3);
  EXPECT_EQ(rerun, failing);
  EXPECT_EQ(store.Rows().size(), 30u);
  // A third run has nothing to do.
  int calls = 0;
  const RunSummary again = RunCounting(cells, &store, &calls);
  EXPECT_EQ(again.skipped, 30);
  EXPECT_EQ(calls, 0);
}

TEST(ExperimentRunnerTest, StopRequestStartsNoNewCell) {
  const Experiment e = ParseExperiment(kFig11b, "fig11b.toml");
  const std::vector<Cell> cells = e.Cells();
  const std::string path = testing::MakeTempDir() + "/results.csv";
  ResultsStore store(path, e.AxisNames());
  int calls = 0;
  const RunSummary s = RunCells(
      {.threads = 1, .progress = false}, cells,
      [&](const Cell& c) {
        if (++calls == 5) RequestStop();
        return FakeResult(c);
      },
      &store);
  ClearStopRequest();
  // The stop arrived while cell 5 ran: a real cell would have stopped early
  // with partial metrics, so it is not stored and runs again on resume.
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(s.finished, 4);
  EXPECT_EQ(s.not_started, 26);
  EXPECT_EQ(ResultsStore(path, e.AxisNames()).Rows().size(), 4u);
  ResultsStore resumed(path, e.AxisNames());
  const RunSummary rest = RunCounting(cells, &resumed, &calls);
  EXPECT_EQ(rest.skipped, 4);
  EXPECT_EQ(rest.finished, 26);
  EXPECT_EQ(calls, 5 + 26);
}

// The Fig. 11(b) experiment with its output_dir moved to `dir`.
Experiment Fig11bWritingTo(const std::string& dir) {
  const std::string text = std::string(kFig11b).replace(std::string(kFig11b).find("out/fig11b"),
                                                        std::string("out/fig11b").size(), dir);
  return ParseExperiment(text, "fig11b.toml");
}

// A cell function that counts its calls (under *mutex) and returns
// FakeResult.
CellFunction CountingFake(int* calls, std::mutex* mutex) {
  return [calls, mutex](const Cell& c) {
    std::lock_guard<std::mutex> lock(*mutex);
    ++*calls;
    return FakeResult(c);
  };
}

TEST(ExperimentRunnerTest, RunExperimentWritesResultsAndPlotsAndResumes) {
  const std::string dir = testing::MakeTempDir() + "/sweep";
  const Experiment e = Fig11bWritingTo(dir);
  int calls = 0;
  std::mutex mutex;
  const CellFunction fake = CountingFake(&calls, &mutex);
  const ExperimentReport first = RunExperiment({.threads = 2, .progress = false}, e, fake);
  EXPECT_EQ(first.summary.finished, 30);
  EXPECT_EQ(calls, 30);
  EXPECT_TRUE(std::filesystem::exists(dir + "/results.csv"));
  ASSERT_EQ(first.plots.size(), 3u);  // two sequences + pooled
  // The default table: one row per sequence, one column per h_min x arrangement.
  EXPECT_EQ(ReadTextFile(first.tables_path, "tables"), first.tables);
  EXPECT_NE(first.tables.find("| sequence | sequences | 10 accumulation |"), std::string::npos)
      << first.tables;
  EXPECT_NE(first.tables.find("| egtest01 | 1 |"), std::string::npos) << first.tables;
  for (const PlotOutcome& p : first.plots) {
    EXPECT_TRUE(std::filesystem::exists(p.script_path));
    if (FindGnuplot()) {
      EXPECT_TRUE(p.png_written) << p.message;
      EXPECT_GT(std::filesystem::file_size(p.png_path), 0u);
    }
  }
  const ExperimentReport second = RunExperiment({.threads = 2, .progress = false}, e, fake);
  EXPECT_EQ(second.summary.skipped, 30);
  EXPECT_EQ(calls, 30);
  EXPECT_EQ(second.plots.size(), 3u);
}

// Finished cells of another build are not resumed: that would present old
// figures as the current program's.
TEST(ExperimentRunnerTest, RefusesToResumeCellsOfAnotherBuild) {
  const std::string dir = testing::MakeTempDir() + "/sweep";
  const Experiment e = Fig11bWritingTo(dir);
  int calls = 0;
  std::mutex mutex;
  const CellFunction fake = CountingFake(&calls, &mutex);
  RunnerOptions a{.threads = 2, .progress = false, .build_id = "program 1"};
  RunnerOptions b = a;
  b.build_id = "program 2";
  EXPECT_EQ(RunExperiment(a, e, fake).summary.finished, 30);
  EXPECT_EQ(ReadTextFile(dir + "/results.csv.build", "build"), "program 1\n");
  EXPECT_EQ(RunExperiment(a, e, fake).summary.skipped, 30);
  try {
    RunExperiment(b, e, fake);
    ADD_FAILURE() << "resumed another build's cells";
  } catch (const Error& err) {
    const std::string what = err.what();
    EXPECT_NE(what.find(dir + "/results.csv: its 30 finished cells"), std::string::npos) << what;
    EXPECT_NE(what.find("another aerostack build"), std::string::npos) << what;
  }
  EXPECT_EQ(calls, 30);
  EXPECT_EQ(ReadResults(dir + "/results.csv", e.AxisNames()).size(), 30u);  // nothing lost
  // A results file without a recorded build is refused too; an unchecked run
  // (empty build_id) resumes it.
  std::filesystem::remove(dir + "/results.csv.build");
  EXPECT_THROW(RunExperiment(a, e, fake), Error);
  EXPECT_EQ(RunExperiment({.threads = 2, .progress = false}, e, fake).summary.skipped, 30);
  // Deleting the results runs every cell again under the new build.
  std::filesystem::remove(dir + "/results.csv");
  EXPECT_EQ(RunExperiment(b, e, fake).summary.finished, 30);
  EXPECT_EQ(ReadTextFile(dir + "/results.csv.build", "build"), "program 2\n");
  EXPECT_EQ(calls, 60);
}

TEST(ResultsStoreTest, RefusesAFileOfAnotherGrid) {
  const std::string path = testing::MakeTempDir() + "/results.csv";
  { ResultsStore store(path, {"stacking.h_min"}); }
  EXPECT_THROW(ResultsStore(path, {"stacking.h_min", "stacking.arrangement"}), Error);
}

TEST(ResultsStoreTest, CsvQuotingRoundTrips) {
  for (const std::string s : {"plain", "a,b", "say \"hi\"", "", "x,\"y\",z"}) {
    const std::vector<std::string> f = SplitCsvLine(CsvField(s) + "," + CsvField("next"));
    ASSERT_EQ(f.size(), 2u) << s;
    EXPECT_EQ(f[0], s);
    EXPECT_EQ(f[1], "next");
  }
}

}  // namespace
}  // namespace aerostack
