#include "aerostack/detection/detector_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "aerostack/util/error.h"
#include "aerostack/util/test_support.h"

namespace aerostack {
namespace {

using ::testing::HasSubstr;

DetectorModel SmallModel() {
  DetectorModel m;
  m.object_box = {4.5, 8.25, 7, 15.5};
  m.threshold = -0.125;
  m.trees = BoostedTrees(2, m.feature_dim());
  std::mt19937 rng(1);
  for (int t = 0; t < 5; ++t) {
    int32_t f[3];
    float thr[3], leaf[4];
    for (int n = 0; n < 3; ++n) {
      f[n] = static_cast<int32_t>(rng() % m.feature_dim());
      thr[n] = std::uniform_real_distribution<float>(0, 3)(rng);
    }
    for (float& l : leaf) l = std::uniform_real_distribution<float>(-2, 2)(rng);
    m.trees.AddTree(f, thr, leaf);
  }
  return m;
}

std::string WriteText(const std::string& text) {
  const std::string path = testing::MakeTempDir() + "/m.model";
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string LoadError(const std::string& text) {
  const std::string path = WriteText(text);
  try {
    LoadDetectorModel(path);
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr(path));             // names the file
    EXPECT_EQ(what.find('\n'), std::string::npos);  // one line
    return what;
  }
  ADD_FAILURE() << "no error for:\n" << text.substr(0, 200);
  return "";
}

TEST(DetectorModelTest, RoundTripIsExactAndBytesAreStable) {
  const DetectorModel m = SmallModel();
  const std::string text = FormatDetectorModel(m);
  const std::string path = WriteText(text);
  const DetectorModel back = LoadDetectorModel(path);
  EXPECT_TRUE(back.trees == m.trees);
  EXPECT_EQ(back.object_box, m.object_box);
  EXPECT_EQ(back.threshold, m.threshold);
  EXPECT_EQ(back.channels, m.channels);
  EXPECT_EQ(FormatDetectorModel(back), text);
}

TEST(DetectorModelTest, WrongMagicIsRejected) {
  std::string text = FormatDetectorModel(SmallModel());
  text.replace(0, 9, "something");
  EXPECT_THAT(LoadError(text), HasSubstr("not an aerostack detector model"));
}

TEST(DetectorModelTest, WrongVersionIsRejected) {
  std::string text = FormatDetectorModel(SmallModel());
  text.replace(text.find("version 1"), 9, "version 7");
  EXPECT_THAT(LoadError(text), HasSubstr("unsupported model version 7"));
}

TEST(DetectorModelTest, TruncatedFileIsRejectedWhereverItIsCut) {
  const std::string text = FormatDetectorModel(SmallModel());
  // Cut at every line boundary and in the middle of the tree lines.
  for (size_t cut = 1; cut + 1 < text.size(); cut += 37) {
    const std::string what = LoadError(text.substr(0, cut));
    EXPECT_FALSE(what.empty()) << "cut at " << cut;
  }
  const std::string no_end = text.substr(0, text.rfind("end"));
  EXPECT_THAT(LoadError(no_end), HasSubstr("truncated"));
  const size_t third_tree = text.find("\nt ", text.find("\nt ", text.find("\nt ") + 1) + 1);
  EXPECT_THAT(LoadError(text.substr(0, third_tree + 1)), HasSubstr("truncated"));
}

TEST(DetectorModelTest, WrongFeatureDimensionIsRejected) {
  std::string text = FormatDetectorModel(SmallModel());
  text.replace(text.find("feature_dim 1024"), 16, "feature_dim 1000");
  EXPECT_THAT(LoadError(text), HasSubstr("feature_dim 1000 does not match"));
  // A channel configuration that changes the dimension is caught the same way.
  text = FormatDetectorModel(SmallModel());
  text.replace(text.find("orientation_bins 6"), 18, "orientation_bins 4");
  EXPECT_THAT(LoadError(text), HasSubstr("does not match"));
}

TEST(DetectorModelTest, FeatureIndexOutsideDimensionIsRejected) {
  std::string text = FormatDetectorModel(SmallModel());
  const size_t t = text.find("\nt ") + 3;
  text.replace(t, text.find(' ', t) - t, "5000");
  EXPECT_THAT(LoadError(text), HasSubstr("feature index 5000 outside"));
}

TEST(DetectorModelTest, GarbageNumbersAndMissingFileAreRejected) {
  std::string text = FormatDetectorModel(SmallModel());
  text.replace(text.find("threshold -0.125"), 16, "threshold nan");
  EXPECT_THAT(LoadError(text), HasSubstr("not a finite number"));
  EXPECT_THAT(LoadError(""), HasSubstr("empty"));
  EXPECT_THROW(LoadDetectorModel("/nonexistent/dir/x.model"), Error);
}

}  // namespace
}  // namespace aerostack
