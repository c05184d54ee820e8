// Golden test: the paper's Table 2 (Teutsch, Krueger, Beyerer 2017, Sec. 5.2)
// precision, recall, f-score and N-MODA, recomputed from its printed TP/FP/FN
// counts for all 16 columns (4 videos x {segmentation, detection} x
// {without, with stacking}).
//
// Printed values have 3 decimals and the paper rounds some and truncates
// others (METHOD.md item 1.4), so a value passes if it rounds (|x - printed|
// <= 0.0005) or truncates to the printed number. One printed value is not
// reproduced by its counts: SEQ1 segmentation precision is printed 0.952, but
// 4322 / (4322 + 223) = 0.95094, i.e. 0.951. The test checks the computed
// 0.951 and that 0.952 is indeed inconsistent (a typo in the paper).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "aerostack/evaluation/metrics.h"

namespace aerostack {
namespace {

struct Table2Column {
  const char* video;
  const char* method;
  long long tp, fp, fn;
  double precision, recall, f_score, n_moda;  // as printed
  long long table1_vehicle_boxes;             // Table 1, "moving vehicles: single detections"
};

// Transcribed from paper/image_stacking_2017.md, Tables 1 and 2.
const std::vector<Table2Column>& Table2() {
  static const std::vector<Table2Column> table = {
      {"SEQ1", "segmentation", 4322, 223, 409, 0.951 /* printed 0.952, see above */, 0.913, 0.931,
       0.866, 4731},
      {"SEQ1", "segmentation+stacking", 4389, 214, 342, 0.954, 0.928, 0.940, 0.882, 4731},
      {"SEQ1", "detection", 4463, 83, 268, 0.982, 0.943, 0.962, 0.925, 4731},
      {"SEQ1", "detection+stacking", 4461, 67, 270, 0.985, 0.943, 0.964, 0.928, 4731},
      {"SEQ2", "segmentation", 1265, 190, 108, 0.869, 0.921, 0.894, 0.782, 1373},
      {"SEQ2", "segmentation+stacking", 1274, 170, 99, 0.882, 0.928, 0.905, 0.804, 1373},
      {"SEQ2", "detection", 1181, 47, 192, 0.961, 0.860, 0.908, 0.825, 1373},
      {"SEQ2", "detection+stacking", 1196, 43, 177, 0.965, 0.871, 0.916, 0.839, 1373},
      {"SEQ3", "segmentation", 4755, 200, 191, 0.960, 0.961, 0.961, 0.920, 4946},
      {"SEQ3", "segmentation+stacking", 4752, 181, 194, 0.963, 0.961, 0.962, 0.924, 4946},
      {"SEQ3", "detection", 4802, 165, 144, 0.967, 0.971, 0.969, 0.937, 4946},
      {"SEQ3", "detection+stacking", 4761, 140, 185, 0.971, 0.963, 0.967, 0.934, 4946},
      {"EgTest01", "segmentation", 6812, 128, 54, 0.982, 0.992, 0.987, 0.973, 6866},
      {"EgTest01", "segmentation+stacking", 6807, 108, 59, 0.984, 0.991, 0.988, 0.976, 6866},
      {"EgTest01", "detection", 6726, 73, 140, 0.989, 0.980, 0.984, 0.968, 6866},
      {"EgTest01", "detection+stacking", 6677, 69, 189, 0.990, 0.972, 0.981, 0.962, 6866},
  };
  return table;
}

// Half a unit of the 3rd decimal, plus room for binary representation.
constexpr double kRoundingTolerance = 0.0005 + 1e-12;

bool MatchesPrinted(double computed, double printed) {
  if (std::fabs(computed - printed) <= kRoundingTolerance) return true;               // rounded
  return std::fabs(std::floor(computed * 1000.0 + 1e-9) / 1000.0 - printed) < 1e-12;  // truncated
}

void ExpectColumn(const Table2Column& c, const EvaluationResult& r) {
  const std::string what = std::string(c.video) + " " + c.method;
  EXPECT_TRUE(MatchesPrinted(r.precision, c.precision)) << what << " precision " << r.precision;
  EXPECT_TRUE(MatchesPrinted(r.recall, c.recall)) << what << " recall " << r.recall;
  EXPECT_TRUE(MatchesPrinted(r.f_score, c.f_score)) << what << " f-score " << r.f_score;
  EXPECT_TRUE(MatchesPrinted(r.n_moda, c.n_moda)) << what << " N-MODA " << r.n_moda;
}

TEST(Table2GoldenTest, FormulasReproduceAllSixteenColumns) {
  ASSERT_EQ(Table2().size(), 16u);
  for (const Table2Column& c : Table2()) {
    EvaluationResult r;
    r.precision = Precision(c.tp, c.fp);
    r.recall = Recall(c.tp, c.fn);
    r.f_score = FScore(r.precision, r.recall);
    r.n_moda = NModa(c.tp, c.fp, c.fn);
    ExpectColumn(c, r);
    // N_G = TP + FN must be Table 1's count of vehicle boxes: DCOs are not
    // counted as objects.
    EXPECT_EQ(c.tp + c.fn, c.table1_vehicle_boxes) << c.video << " " << c.method;
  }
}

TEST(Table2GoldenTest, PrintedSeq1SegmentationPrecisionIsATypo) {
  const double p = Precision(4322, 223);
  EXPECT_FALSE(MatchesPrinted(p, 0.952)) << p;
  EXPECT_TRUE(MatchesPrinted(p, 0.951)) << p;
}

// The same counts, produced by the full frame path (matching, DCO handling,
// accumulation): each column is rebuilt as frames of 20 slots, a slot being a
// TP (GT + overlapping detection), an FN (GT alone), an FP (detection alone)
// or an excused detection on a do-not-care object (must not change anything).
TEST(Table2GoldenTest, FramePathReproducesAllSixteenColumns) {
  const EvaluationOptions options;
  for (const Table2Column& c : Table2()) {
    std::vector<char> kinds;  // 't', 'n', 'p', 'd'
    kinds.insert(kinds.end(), c.tp, 't');
    kinds.insert(kinds.end(), c.fn, 'n');
    kinds.insert(kinds.end(), c.fp, 'p');
    kinds.insert(kinds.end(), 37, 'd');
    // Interleave deterministically so frames mix the kinds.
    std::vector<char> order;
    const size_t stride = 7;
    for (size_t start = 0; start < stride; ++start)
      for (size_t i = start; i < kinds.size(); i += stride) order.push_back(kinds[i]);
    EvaluationAccumulator acc;
    const int slots = 20;
    for (size_t first = 0, frame = 0; first < order.size(); first += slots, ++frame) {
      std::vector<GtObject> gt;
      std::vector<Box> det;
      for (size_t k = first; k < std::min(order.size(), first + slots); ++k) {
        const double x = 40.0 * static_cast<double>(k - first);
        const Box slot_box{x, 100, 10, 20};
        const Box shifted{x + 2, 103, 10, 20};
        switch (order[k]) {
          case 't':
            gt.push_back({.box = slot_box});
            det.push_back(shifted);
            break;
          case 'n':
            gt.push_back({.box = slot_box});
            break;
          case 'p':
            det.push_back(shifted);
            break;
          case 'd':
            gt.push_back(
                {.box = slot_box, .consider = false, .object_class = ObjectClass::kBicycle});
            det.push_back(shifted);
            break;
        }
      }
      acc.Add(MatchFrame(options, static_cast<int>(frame), gt, det));
    }
    const EvaluationResult r = acc.Result(ModpConvention::kF4de);
    EXPECT_EQ(r.tp, c.tp);
    EXPECT_EQ(r.fp, c.fp);
    EXPECT_EQ(r.fn, c.fn);
    EXPECT_EQ(r.dnc_excused, 37);
    ExpectColumn(c, r);
  }
}

}  // namespace
}  // namespace aerostack
