// The [[table]] aggregation on a small hand-made results set: every expected
// value below is computed by hand from the counts (f = 2TP / (2TP + FP + FN)).
#include "aerostack/evaluation/results_table.h"

#include <gtest/gtest.h>

#include <fstream>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

constexpr double kEps = 1e-12;

const char* kGrid = R"toml(
output_dir = "o"
[[sequence]]
preset = "urban"
seed = 1
[[sequence]]
preset = "urban"
seed = 2
[[sequence]]
preset = "calm"
seed = 1
[grid]
"pipeline.method" = ["segmentation", "detector"]
"pipeline.stacking" = ["off", "median"]
)toml";

const char* kTables = R"toml(
[[table]]
rows = "preset"
columns = ["pipeline.method", "pipeline.stacking"]
baseline = "pipeline.stacking=off"
title = "f by preset"
[[table]]
rows = ["pipeline.method", "preset"]
columns = "pipeline.stacking"
metric = "merged"
baseline = "pipeline.stacking=off"
)toml";

StoredRow Row(const std::string& seq, const std::string& method, const std::string& stacking,
              double tp, double fp, double fn, double merged) {
  StoredRow r;
  r.sequence = seq;
  r.labels = {method, stacking};
  r.cell = seq + "|pipeline.method=" + method + "|pipeline.stacking=" + stacking;
  r.metrics = {{"tp", tp}, {"fp", fp}, {"fn", fn}, {"merged", merged}, {"n_modp", 0.5}};
  r.metrics["f_score"] = FScore(Precision(tp, fp), Recall(tp, fn));
  return r;
}

// urban-1 segmentation: off f 16/20 = 0.8, median f 18/20 = 0.9.
// urban-2 segmentation: off f 12/16 = 0.75, median f 10/15 = 0.667.
// urban detector: off f 10/15 on both seeds, median only on seed 1 (a tie).
// calm-1 segmentation: off f 1, median f 18/19; calm detector: nothing.
std::vector<StoredRow> HandMadeRows() {
  return {
      Row("urban-1", "segmentation", "off", 8, 2, 2, 4),
      Row("urban-1", "segmentation", "median", 9, 1, 1, 1),
      Row("urban-2", "segmentation", "off", 6, 4, 0, 2),
      Row("urban-2", "segmentation", "median", 5, 0, 5, 2),
      Row("urban-1", "detector", "off", 5, 0, 5, 0),
      Row("urban-2", "detector", "off", 5, 0, 5, 3),
      Row("urban-1", "detector", "median", 5, 0, 5, 1),
      Row("calm-1", "segmentation", "off", 10, 0, 0, 0),
      Row("calm-1", "segmentation", "median", 9, 0, 1, 0),
      Row("urban-9", "segmentation", "off", 100, 0, 0, 0),  // not in this grid: ignored
  };
}

TEST(ResultsTableTest, PoolsCountsAveragesRunsAndCountsWinsOverTheBaseline) {
  const Experiment e = ParseExperiment(std::string(kGrid) + kTables, "t.toml");
  ASSERT_EQ(e.tables.size(), 2u);
  const ResultsTable t = BuildResultsTable(e, e.tables[0], HandMadeRows());
  EXPECT_EQ(t.row_labels, (std::vector<std::vector<std::string>>{{"urban"}, {"calm"}}));
  EXPECT_EQ(t.row_sequences, (std::vector<int>{2, 1}));
  EXPECT_EQ(t.column_names, (std::vector<std::string>{"segmentation off", "segmentation median",
                                                      "detector off", "detector median"}));
  const TableCell& seg_off = t.cells[0][0];
  EXPECT_TRUE(seg_off.is_baseline);
  EXPECT_EQ(seg_off.rows, 2);
  EXPECT_NEAR(seg_off.pooled, 28.0 / 36.0, kEps);  // TP 14, FP 6, FN 2
  EXPECT_NEAR(seg_off.mean, (0.8 + 0.75) / 2, kEps);
  const TableCell& seg_median = t.cells[0][1];
  EXPECT_FALSE(seg_median.is_baseline);
  EXPECT_NEAR(seg_median.pooled, 28.0 / 35.0, kEps);  // TP 14, FP 1, FN 6
  EXPECT_NEAR(seg_median.mean, (0.9 + 10.0 / 15.0) / 2, kEps);
  EXPECT_EQ(seg_median.wins, 1);  // seed 1 beats off, seed 2 does not
  EXPECT_EQ(seg_median.compared, 2);
  const TableCell& det_median = t.cells[0][3];
  EXPECT_EQ(det_median.rows, 1);
  EXPECT_EQ(det_median.expected, 2);
  EXPECT_EQ(det_median.wins, 0);  // a tie is no win
  EXPECT_EQ(det_median.compared, 1);
  EXPECT_NEAR(t.cells[1][1].pooled, 18.0 / 19.0, kEps);
  EXPECT_EQ(t.cells[1][1].compared, 1);
  EXPECT_EQ(t.cells[1][1].wins, 0);
  EXPECT_EQ(t.cells[1][2].rows, 0);
  EXPECT_TRUE(std::isnan(t.cells[1][2].pooled));

  const std::string md = FormatMarkdownTable(t);
  EXPECT_EQ(md.substr(0, md.find("\n|---")),
            "f by preset\n\n| preset | sequences | segmentation off | segmentation median | "
            "detector off | detector median |");
  EXPECT_NE(md.find("| urban | 2 | 0.778 / 0.775 | 0.800 / 0.783 (1/2) | 0.667 / 0.667 | "
                    "0.667 (0/1) [1 of 2] |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| calm | 1 | 1.000 | 0.947 (0/1) | - | - |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("pipeline.stacking=off partner score higher"), std::string::npos) << md;
}

TEST(ResultsTableTest, CountMetricsAreSummedAndFewerIsBetter) {
  const Experiment e = ParseExperiment(std::string(kGrid) + kTables, "t.toml");
  const ResultsTable t = BuildResultsTable(e, e.tables[1], HandMadeRows());
  // Rows grouped by method first, then preset, in file order.
  EXPECT_EQ(t.row_labels, (std::vector<std::vector<std::string>>{{"segmentation", "urban"},
                                                                 {"segmentation", "calm"},
                                                                 {"detector", "urban"},
                                                                 {"detector", "calm"}}));
  EXPECT_EQ(t.cells[0][0].pooled, 6);  // 4 + 2
  EXPECT_EQ(t.cells[0][1].pooled, 3);  // 1 + 2
  EXPECT_EQ(t.cells[0][1].wins, 1);    // 1 < 4; 2 = 2 is no win
  EXPECT_EQ(t.cells[2][0].pooled, 3);
  EXPECT_EQ(t.cells[2][1].pooled, 1);
  EXPECT_EQ(t.cells[2][1].wins, 0);  // seed 1: median 1 merged, off 0
  EXPECT_EQ(t.cells[2][1].compared, 1);
  const std::string md = FormatMarkdownTable(t);
  EXPECT_NE(md.find("| segmentation | urban | 2 | 6 | 3 (1/2) |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("score lower"), std::string::npos) << md;
}

TEST(ResultsTableTest, DefaultTableAndSpecErrors) {
  const Experiment e = ParseExperiment(kGrid, "t.toml");
  ASSERT_EQ(e.tables.size(), 1u);
  EXPECT_EQ(e.tables[0].rows, (std::vector<std::string>{"sequence"}));
  EXPECT_EQ(e.tables[0].columns, e.AxisNames());
  const ResultsTable t = BuildResultsTable(e, e.tables[0], HandMadeRows());
  ASSERT_EQ(t.row_labels.size(), 3u);
  EXPECT_EQ(t.row_labels[1][0], "urban-2");
  EXPECT_NEAR(t.cells[1][1].pooled, 10.0 / 15.0, kEps);
  for (const char* bad : {
           "[[table]]\nrows = \"seed\"\n",
           "[[table]]\ncolumns = [\"pipeline.threads\"]\n",
           "[[table]]\nrows = \"pipeline.method\"\ncolumns = [\"pipeline.method\"]\n",
           "[[table]]\nmetric = \"accuracy\"\n",
           "[[table]]\ncolumns = [\"pipeline.method\"]\nbaseline = \"pipeline.stacking=off\"\n",
           "[[table]]\nbaseline = \"pipeline.stacking=mean\"\n",
           "[[table]]\nbaseline = \"off\"\n",
           "[[table]]\nsort = 1\n",
           "table = 3\n",
       }) {
    EXPECT_THROW(ParseExperiment(std::string(kGrid) + bad, "t.toml"), Error) << bad;
  }
}

TEST(ResultsTableTest, ReadResultsLeavesTheFileAloneAndSkipsATornLine) {
  const Experiment e = ParseExperiment(kGrid, "t.toml");
  const std::string path = testing::MakeTempDir() + "/results.csv";
  EXPECT_THROW(ReadResults(path, e.AxisNames()), Error);
  {
    ResultsStore store(path, e.AxisNames());
    EvaluationResult r;
    r.tp = 8;
    r.fp = 2;
    r.fn = 2;
    r.merged = 3;
    store.Append(e.Cells()[0], r, 1.0);
  }
  { std::ofstream(path, std::ios::app) << "urban-1|pipeline.method=segm"; }
  const std::string before = ReadTextFile(path, "results");
  const std::vector<StoredRow> rows = ReadResults(path, e.AxisNames());
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].metrics.at("merged"), 3);
  EXPECT_EQ(ReadTextFile(path, "results"), before);
  EXPECT_THROW(ReadResults(path, {"pipeline.method"}), Error);
  PooledMetrics p;
  p.Add(rows[0]);
  p.Add(rows[0]);
  EXPECT_EQ(p.Value("merged"), 6);
  EXPECT_NEAR(p.Value("f_score"), 0.8, kEps);
}

}  // namespace
}  // namespace aerostack
