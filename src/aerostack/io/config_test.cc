#include "aerostack/io/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aerostack/io/frame_source.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

using ::testing::HasSubstr;

struct Fixture {
  FrameSourceOptions input;
  OptionSet set{FrameSourceOptions::kSection};
  Fixture() { input.DescribeFields(&set); }
  std::vector<OptionSet*> sets() { return {&set}; }
};

std::string ErrorOf(const std::string& text) {
  Fixture f;
  try {
    ApplyConfigText(text, "c.toml", f.sets());
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(Config, AppliesValues) {
  Fixture f;
  ApplyConfigText("[input]\nfps = 30\nmax_frames = 10\n", "c.toml", f.sets());
  EXPECT_DOUBLE_EQ(f.input.fps, 30.0);
  EXPECT_EQ(f.input.max_frames, 10);
  ApplyAssignment("input.fps=12.5", f.sets());
  EXPECT_DOUBLE_EQ(f.input.fps, 12.5);
}

TEST(Config, RejectsWithKeyNamed) {
  EXPECT_THAT(ErrorOf("[input]\nfpz = 3\n"), HasSubstr("unknown config key input.fpz"));
  EXPECT_THAT(ErrorOf("[inputs]\nfps = 3\n"), HasSubstr("unknown config section [inputs]"));
  EXPECT_THAT(ErrorOf("[input]\nmax_frames = \"ten\"\n"), HasSubstr("input.max_frames must be"));
  EXPECT_THAT(ErrorOf("[input]\nfps = -3.0\n"), HasSubstr("input.fps"));
  EXPECT_THAT(ErrorOf("[input]\nfps = -3.0\n"), HasSubstr("c.toml:2"));
  EXPECT_THAT(ErrorOf("[input\nfps = 3\n"), HasSubstr("invalid TOML"));
}

TEST(Config, DefaultsRoundTrip) {
  Fixture f;
  f.input.fps = 29.97;
  const std::string text = FormatConfig(f.sets());
  EXPECT_THAT(text, HasSubstr("# frame rate in Hz"));
  Fixture g;
  ApplyConfigText(text, "defaults.toml", g.sets());
  EXPECT_DOUBLE_EQ(g.input.fps, 29.97);
}

}  // namespace
}  // namespace aerostack
