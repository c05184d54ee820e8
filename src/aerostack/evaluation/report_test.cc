#include "aerostack/evaluation/report.h"

#include <gtest/gtest.h>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

TEST(ReportTest, TableHasTable2RowsAndOneColumnPerResult) {
  EvaluationAccumulator acc;
  acc.Add(MatchFrame({}, 0, {GtObject{.box = {0, 0, 10, 10}}}, {{0, 0, 10, 10}, {50, 50, 5, 5}}));
  const EvaluationResult r = acc.Result(ModpConvention::kF4de);
  const std::string table = FormatResultTable({{"without", r}, {"with_stacking", r}});
  for (const char* row : {"TP", "FP", "FN", "Precision", "Recall", "f-score", "N-MODA",
                          "N-MODP (f4de)", "N-MODP (clear)", "merged"})
    EXPECT_NE(table.find(row), std::string::npos) << row;
  EXPECT_NE(table.find("with_stacking"), std::string::npos);
  EXPECT_NE(table.find("0.500"), std::string::npos) << table;  // precision 1/2
  const nlohmann::json j = ResultToJson(r);
  EXPECT_EQ(j["tp"], 1);
  EXPECT_EQ(j["fp"], 1);
  EXPECT_DOUBLE_EQ(j["precision"].get<double>(), 0.5);
  EXPECT_EQ(j["n_modp_convention"], "f4de");
  EXPECT_EQ(j["merged"], 0);
}

TEST(ReportTest, FrameRangeSyntax) {
  EvaluationOptions o;
  ParseFrameRange("10:20", "--frames", &o);
  EXPECT_EQ(o.first_frame, 10);
  EXPECT_EQ(o.last_frame, 20);
  ParseFrameRange("5:", "--frames", &o);
  EXPECT_EQ(o.first_frame, 5);
  EXPECT_EQ(o.last_frame, -1);
  ParseFrameRange(":7", "--frames", &o);
  EXPECT_EQ(o.first_frame, 0);
  EXPECT_EQ(o.last_frame, 7);
  for (const char* bad : {"", ":", "7", "a:b", "3:1", "-1:4", "1:2:3", "1.5:3"})
    EXPECT_THROW(ParseFrameRange(bad, "--frames", &o), Error) << bad;
}

TEST(ReportTest, ClassList) {
  EXPECT_EQ(ParseClassList("motorcycle,bicycle", "--dnc-class"),
            (std::set<ObjectClass>{ObjectClass::kMotorcycle, ObjectClass::kBicycle}));
  EXPECT_EQ(ParseClassList(" 7 ", "--dnc-class"),
            (std::set<ObjectClass>{ObjectClass::kPedestrian}));
  EXPECT_TRUE(ParseClassList("none", "--dnc-class").empty());
  EXPECT_THROW(ParseClassList("car,plane", "--dnc-class"), Error);
}

}  // namespace
}  // namespace aerostack
