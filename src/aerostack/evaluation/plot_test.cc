#include "aerostack/evaluation/plot.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

const char* kSweep = R"toml(
output_dir = "o"
[[sequence]]
name = "a"
preset = "urban"
[[sequence]]
name = "b"
preset = "dense"
[grid]
stacking.h_min = [10, 25, 50]
stacking.arrangement = ["accumulation", "mean", "median"]
)toml";

// Rows as a sweep would store them: tp = 100 + h_min + 10 * arrangement index.
std::vector<StoredRow> FakeRows(const Experiment& e) {
  std::vector<StoredRow> rows;
  for (const Cell& c : e.Cells()) {
    StoredRow r;
    r.cell = c.key;
    r.sequence = c.sequence_name;
    r.labels = c.labels;
    const double tp = 100 + std::stod(c.labels[0]) + 10 * c.value_index[1];
    r.metrics = {{"tp", tp}, {"fp", 10.0 + c.sequence}, {"fn", 20.0}, {"n_modp", 0.6}};
    r.metrics["f_score"] = FScore(Precision(tp, 10 + c.sequence), Recall(tp, 20));
    rows.push_back(r);
  }
  return rows;
}

TEST(PlotTest, FiguresGroupBySequenceAndSeries) {
  const Experiment e = ParseExperiment(kSweep, "sweep.toml");
  const std::vector<PlotFigure> figures = FiguresFromRows(e, e.plots[0], FakeRows(e));
  ASSERT_EQ(figures.size(), 3u);  // a, b, pooled
  EXPECT_NE(figures[0].title.find("a"), std::string::npos);
  EXPECT_NE(figures[2].title.find("all sequences"), std::string::npos);
  const PlotFigure& a = figures[0];
  EXPECT_FALSE(a.categorical_x);
  ASSERT_EQ(a.series.size(), 3u);
  EXPECT_EQ(a.series[0].name, "accumulation");
  EXPECT_EQ(a.series[2].name, "median");
  ASSERT_EQ(a.series[1].points.size(), 3u);
  EXPECT_EQ(a.series[1].points[2].x, 50.0);
  const double tp = 100 + 50 + 10;
  EXPECT_NEAR(a.series[1].points[2].y, FScore(Precision(tp, 10), Recall(tp, 20)), 1e-12);
  // Pooled: counts of both sequences summed.
  const PlotPoint& pooled = figures[2].series[0].points[0];
  EXPECT_NEAR(pooled.y, FScore(Precision(220, 21), Recall(220, 40)), 1e-12);
}

TEST(PlotTest, WritesPngWithGnuplot) {
  if (!FindGnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: gnuplot-nox)";
  const Experiment e = ParseExperiment(kSweep, "sweep.toml");
  const std::vector<PlotFigure> figures = FiguresFromRows(e, e.plots[0], FakeRows(e));
  const std::string dir = testing::MakeTempDir();
  const PlotOutcome out = WritePlot(figures[0], dir + "/" + figures[0].name);
  EXPECT_TRUE(out.png_written) << out.message;
  EXPECT_GT(std::filesystem::file_size(out.png_path), 1000u);
  const std::string png = ReadTextFile(out.png_path, "png");
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_NE(ReadTextFile(out.script_path, "gp").find("linespoints"), std::string::npos);
}

TEST(PlotTest, MissingGnuplotStillWritesDataAndScript) {
  const std::string dir = testing::MakeTempDir();
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", dir.c_str(), 1);
  PlotFigure f;
  f.name = "fig";
  f.title = "t";
  f.series = {{"median", {{10, "10", 0.9}, {25, "25", 0.95}}}};
  const PlotOutcome out = WritePlot(f, dir + "/fig");
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(out.png_written);
  EXPECT_NE(out.message.find("gnuplot not found"), std::string::npos) << out.message;
  EXPECT_EQ(out.message.find('\n'), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out.script_path));
  EXPECT_NE(ReadTextFile(out.data_path, "dat").find("25\t0.95"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out.png_path));
}

}  // namespace
}  // namespace aerostack
