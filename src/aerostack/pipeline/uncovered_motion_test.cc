#include "aerostack/pipeline/uncovered_motion.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace aerostack {
namespace {

// Two cars side by side in one motion cluster: car 1 (x 100..106, y 100..114)
// has a stack that gave its box; car 2 (x 110..116) has none.
const Box kCar1{100, 100, 6, 14};
const Box kCar2{110, 100, 6, 14};

std::vector<cv::Point2d> VectorsOn(const Box& car, int n) {
  std::vector<cv::Point2d> v;
  for (int i = 0; i < n; ++i) v.push_back({car.x + 1 + i % 4, car.y + 1 + 3 * (i / 4)});
  return v;
}

std::vector<cv::Point2d> Members(int on_car1, int on_car2) {
  std::vector<cv::Point2d> m = VectorsOn(kCar1, on_car1);
  for (const cv::Point2d& p : VectorsOn(kCar2, on_car2)) m.push_back(p);
  return m;
}

TEST(UncoveredMotionTest, CountsTheVectorsOutsideEveryStackedBox) {
  const std::vector<Box> stacked{kCar1};
  EXPECT_EQ(CountUncovered(Members(6, 5), stacked, 0), 5);
  EXPECT_EQ(CountUncovered(Members(6, 0), stacked, 0), 0);
  EXPECT_EQ(CountUncovered(Members(6, 5), {}, 0), 11);
  EXPECT_EQ(CountUncovered(Members(6, 5), {kCar1, kCar2}, 0), 0);
  // A margin of 5.5 px reaches car 2's first column (x = 111, 2 vectors).
  EXPECT_EQ(CountUncovered(Members(6, 5), stacked, 4.0), 5);
  EXPECT_EQ(CountUncovered(Members(6, 5), stacked, 5.5), 3);
  EXPECT_TRUE(IsCovered({105.9, 113.9}, stacked, 0));
  EXPECT_FALSE(IsCovered({106.0, 107.0}, stacked, 0));
  EXPECT_TRUE(IsCovered({106.0, 107.0}, stacked, 0.5));
}

TEST(UncoveredMotionTest, KeepsABoxOnTheVehicleWithoutAStackOnly) {
  const std::vector<Box> stacked{kCar1};
  const std::vector<cv::Point2d> members = Members(6, 5);
  // Car 2 alone: 5 uncovered, 0 covered.
  EXPECT_TRUE(KeepUncoveredBox(Pad(kCar2, 1), members, stacked, 0, 3));
  // Both cars in one box: holds car 1's stacked box centre.
  EXPECT_FALSE(KeepUncoveredBox(Box{99, 99, 18, 16}, members, stacked, 0, 3));
  // A larger blob around car 1 reaching into car 2's first column.
  EXPECT_FALSE(KeepUncoveredBox(Box{98, 98, 14, 18}, members, stacked, 0, 3));
  // Too few vectors of car 2 inside (2 < 3).
  EXPECT_FALSE(KeepUncoveredBox(Box{110, 100, 3, 4}, members, stacked, 0, 3));
  EXPECT_TRUE(KeepUncoveredBox(Box{110, 100, 3, 4}, members, stacked, 0, 2));
  // A box from car 1's last column (x = 104) into car 2, short of car 1's
  // centre (103, 107): kept only while it holds more of car 2's vectors.
  const Box straddling{103.5, 100, 10, 14};
  EXPECT_FALSE(KeepUncoveredBox(straddling, Members(12, 2), stacked, 0, 2));  // 3 covered, 2 not
  EXPECT_TRUE(KeepUncoveredBox(straddling, Members(4, 2), stacked, 0, 2));    // 1 covered, 2 not
  // Nothing stacked: every vector is uncovered.
  EXPECT_TRUE(KeepUncoveredBox(Box{99, 99, 18, 16}, members, {}, 0, 3));
}

// Brute-force oracle on random scenes: a box is kept exactly when the
// counts, done point by point here, satisfy the three rules.
TEST(UncoveredMotionTest, MatchesAPointByPointCountOnRandomScenes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(0, 60), size(2, 20);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Box> stacked(static_cast<size_t>(rng() % 3));
    for (Box& b : stacked) b = {coord(rng), coord(rng), size(rng), size(rng)};
    std::vector<cv::Point2d> members(static_cast<size_t>(rng() % 20));
    for (cv::Point2d& p : members) p = {coord(rng), coord(rng)};
    const Box box{coord(rng), coord(rng), size(rng), size(rng)};
    const double margin = (rng() % 3) * 1.5;
    const int min_vectors = 1 + static_cast<int>(rng() % 4);
    int uncovered = 0, covered = 0, uncovered_all = 0;
    for (const cv::Point2d& p : members) {
      bool in_stack = false;
      for (const Box& b : stacked) {
        in_stack |= p.x >= b.x - margin && p.x < b.x + b.w + margin && p.y >= b.y - margin &&
                    p.y < b.y + b.h + margin;
      }
      uncovered_all += !in_stack;
      if (p.x >= box.x && p.x < box.x + box.w && p.y >= box.y && p.y < box.y + box.h) {
        (in_stack ? covered : uncovered) += 1;
      }
    }
    bool holds_centre = false;
    for (const Box& b : stacked) {
      const double cx = b.x + b.w / 2, cy = b.y + b.h / 2;
      holds_centre |= cx >= box.x && cx < box.x + box.w && cy >= box.y && cy < box.y + box.h;
    }
    ASSERT_EQ(CountUncovered(members, stacked, margin), uncovered_all) << "trial " << trial;
    ASSERT_EQ(KeepUncoveredBox(box, members, stacked, margin, min_vectors),
              !holds_centre && uncovered >= min_vectors && uncovered > covered)
        << "trial " << trial;
  }
}

}  // namespace
}  // namespace aerostack
