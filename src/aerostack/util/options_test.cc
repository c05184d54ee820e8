#include "aerostack/util/options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string_view>

namespace aerostack {

enum class Color { kRed, kGreen };
std::string_view ToString(Color c) { return c == Color::kRed ? "red" : "green"; }
bool FromString(std::string_view s, Color* c) {
  if (s == "red") { *c = Color::kRed; return true; }
  if (s == "green") { *c = Color::kGreen; return true; }
  return false;
}

struct DemoOptions {
  static constexpr const char* kSection = "demo";
  double quantile = 0.15;
  int height = 50;
  bool flag = false;
  std::string name = "x";
  Color color = Color::kRed;
  void DescribeFields(OptionSet* s) {
    s->Add("quantile", &quantile, "quantile", Range{0.0, 1.0});
    s->Add("height", &height, "frames", Range{1, 1000});
    s->Add("flag", &flag, "a flag");
    s->Add("name", &name, "a name");
    s->AddEnum("color", &color, "a color", {Color::kRed, Color::kGreen});
  }
};

using ::testing::HasSubstr;

TEST(OptionSet, SetsEveryKindFromText) {
  DemoOptions o;
  OptionSet s(DemoOptions::kSection);
  o.DescribeFields(&s);
  s.SetFromText("quantile", "0.3");
  s.SetFromText("height", "25");
  s.SetFromText("flag", "true");
  s.SetFromText("name", "abc");
  s.SetFromText("color", "green");
  EXPECT_DOUBLE_EQ(o.quantile, 0.3);
  EXPECT_EQ(o.height, 25);
  EXPECT_TRUE(o.flag);
  EXPECT_EQ(o.name, "abc");
  EXPECT_EQ(o.color, Color::kGreen);
  EXPECT_EQ(s.Find("color")->to_toml(), "\"green\"");
}

TEST(OptionSet, RejectsWithMessageNamingKey) {
  DemoOptions o;
  OptionSet s(DemoOptions::kSection);
  o.DescribeFields(&s);
  try {
    s.SetFromText("quantile", "1.5");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("demo.quantile"));
    EXPECT_THAT(e.what(), HasSubstr("[0.0, 1.0]"));
  }
  EXPECT_THROW(s.SetFromText("height", "2.5"), Error);
  EXPECT_THROW(s.SetFromText("height", "abc"), Error);
  EXPECT_THROW(s.SetFromText("flag", "maybe"), Error);
  EXPECT_THROW(s.SetFromText("color", "blue"), Error);
  EXPECT_THROW(s.SetFromText("nope", "1"), Error);
  EXPECT_DOUBLE_EQ(o.quantile, 0.15);  // unchanged after a rejected value
}

TEST(CheckFields, CatchesOutOfRangeStructValues) {
  DemoOptions o;
  EXPECT_NO_THROW(CheckFields(o));
  o.height = 0;
  EXPECT_THROW(CheckFields(o), Error);
}

}  // namespace aerostack
