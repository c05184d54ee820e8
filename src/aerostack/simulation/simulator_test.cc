// Tests of the simulator against independent expectations: a brute-force
// per-pixel oracle for the label mask, boxes and visibility; the background
// of frame t-1 warped by the written homography against frame t; byte
// determinism; preset vehicle counts; injected faults.
#include "aerostack/simulation/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

SimulationOptions Small(const std::string& preset, int seed = 1) {
  SimulationOptions o;
  o.preset = preset;
  o.width = 320;
  o.height = 240;
  o.frames = 30;
  o.seed = seed;
  o.render_labels = true;
  return o;
}

// Strict inside test by edge half-planes (independent of the scanline fill).
bool Inside(const std::vector<cv::Point2d>& poly, double x, double y) {
  double area = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    area += a.x * b.y - b.x * a.y;
  }
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    const double cross = (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
    if (area > 0 ? cross <= 0 : cross >= 0) return false;
  }
  return true;
}

struct OracleResult {
  int mismatches = 0;
  int checked_objects = 0;
  int occluded_objects = 0;
};

// Rebuilds the label mask pixel by pixel from the written polygons and checks
// every object's box and visibility against it.
OracleResult CheckAgainstOracle(const SimulatedFrame& f) {
  OracleResult res;
  const int W = f.image.cols, H = f.image.rows;
  cv::Mat oracle(H, W, CV_32SC1, cv::Scalar(0));
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      bool occluded = false;
      for (const auto& occ : f.occluders) occluded = occluded || Inside(occ, c, r);
      if (occluded) continue;
      for (int k = static_cast<int>(f.objects.size()) - 1; k >= 0; --k) {
        if (Inside(f.objects[k].body_polygon, c, r)) {
          oracle.at<int32_t>(r, c) = f.objects[k].gt.id;
          break;
        }
      }
    }
  }
  cv::Mat diff = oracle != f.labels;
  res.mismatches = cv::countNonZero(diff);
  for (const auto& obj : f.objects) {
    cv::Mat mask = oracle == obj.gt.id;
    const cv::Rect bb = cv::boundingRect(mask);
    EXPECT_EQ(obj.gt.box, (Box{double(bb.x), double(bb.y), double(bb.width), double(bb.height)}))
        << "object " << obj.gt.id << " frame " << f.index;
    // Full body pixels by brute force over the polygon's bounding box.
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& q : obj.body_polygon) {
      x0 = std::min(x0, q.x), y0 = std::min(y0, q.y);
      x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
    }
    int full = 0;
    for (int r = static_cast<int>(std::floor(y0)); r <= std::ceil(y1); ++r)
      for (int c = static_cast<int>(std::floor(x0)); c <= std::ceil(x1); ++c)
        full += Inside(obj.body_polygon, c, r);
    const int visible = cv::countNonZero(mask);
    EXPECT_EQ(obj.visible_pixels, visible);
    EXPECT_EQ(obj.body_pixels, full);
    EXPECT_NEAR(obj.gt.visibility, double(visible) / full, 1e-12) << "object " << obj.gt.id;
    ++res.checked_objects;
    if (obj.gt.visibility < 0.999) ++res.occluded_objects;
  }
  return res;
}

TEST(SimulatorTest, GroundTruthEqualsBruteForceLabelOracle) {
  for (const char* preset : {"urban", "occlusion", "dense"}) {
    SimulationOptions o = Small(preset);
    o.width = 480;
    o.height = 360;
    o.frames = 21;
    Simulator sim(o);
    SimulatedFrame f;
    OracleResult total;
    while (sim.Next(&f)) {
      if (f.index % 10 != 0) continue;
      const OracleResult r = CheckAgainstOracle(f);
      total.mismatches += r.mismatches;
      total.checked_objects += r.checked_objects;
      total.occluded_objects += r.occluded_objects;
    }
    EXPECT_EQ(total.mismatches, 0) << preset;
    EXPECT_GT(total.checked_objects, 10) << preset;
    // Partly hidden vehicles (occluders, frame border) are part of the check.
    EXPECT_GT(total.occluded_objects, 0) << preset;
  }
}

TEST(SimulatorTest, DoNotCareAndMovingFlags) {
  SimulationOptions o = Small("urban");
  o.two_wheeler_fraction = 0.5;
  o.width = 640;
  o.height = 480;
  Simulator sim(o);
  SimulatedFrame f;
  int two_wheelers = 0, moving = 0, standing = 0;
  while (sim.Next(&f)) {
    for (const auto& obj : f.objects) {
      const bool dnc = obj.gt.object_class == ObjectClass::kMotorcycle ||
                       obj.gt.object_class == ObjectClass::kBicycle;
      EXPECT_EQ(obj.gt.consider, !dnc);
      two_wheelers += dnc;
      EXPECT_EQ(obj.moving, obj.speed_kmh > o.moving_speed_kmh);
      (obj.moving ? moving : standing)++;
      if (obj.moving && f.index > 0) {
        // Image velocity agrees with the speed: |v| px/frame = km/h / 3.6 / fps / gsd (+-zoom).
        const double expect = obj.speed_kmh / 3.6 / o.fps / o.gsd_m_per_px;
        EXPECT_NEAR(std::hypot(obj.velocity_px.x, obj.velocity_px.y), expect, 0.08 * expect + 1e-3);
      }
    }
  }
  EXPECT_GT(two_wheelers, 0);
  EXPECT_GT(moving, 0);
  EXPECT_GT(standing, 0);
}

// Mean absolute difference between frame t and frame t-1 warped by H, over
// background pixels (far from vehicles in both frames, inside both frames).
double BackgroundError(const SimulatedFrame& prev, const SimulatedFrame& curr,
                       const Homography& H) {
  cv::Mat warped, warped_labels, valid;
  cv::warpPerspective(prev.image, warped, cv::Mat(H), curr.image.size(), cv::INTER_LINEAR);
  cv::Mat prev_vehicles = prev.labels != 0, curr_vehicles = curr.labels != 0;
  cv::warpPerspective(prev_vehicles, warped_labels, cv::Mat(H), curr.image.size(),
                      cv::INTER_NEAREST);
  cv::Mat ones(prev.image.size(), CV_8UC1, cv::Scalar(255));
  cv::warpPerspective(ones, valid, cv::Mat(H), curr.image.size(), cv::INTER_NEAREST);
  cv::Mat vehicles = warped_labels | curr_vehicles;
  cv::dilate(vehicles, vehicles, cv::Mat(), cv::Point(-1, -1), 9);
  cv::erode(valid, valid, cv::Mat(), cv::Point(-1, -1), 3);
  cv::Mat use = valid & ~vehicles;
  cv::Mat diff;
  cv::absdiff(warped, curr.image, diff);
  return cv::mean(diff, use)[0];
}

void ExpectHomographiesMatchBackground(SimulationOptions o) {
  o.jpeg_quality = 0;
  o.noise_sigma = 2;
  o.frames = 12;
  Simulator sim(o);
  SimulatedFrame prev, curr;
  ASSERT_TRUE(sim.Next(&prev));
  EXPECT_EQ(prev.H_curr_from_prev, Homography::eye());
  while (sim.Next(&curr)) {
    const double err = BackgroundError(prev, curr, curr.H_curr_from_prev);
    // Two independent noise samples of sigma 2 differ by ~2.3 on average.
    EXPECT_LT(err, 3.5) << "frame " << curr.index << " fault " << o.fault;
    const double err_identity = BackgroundError(prev, curr, Homography::eye());
    EXPECT_GT(err_identity, 2 * err) << "frame " << curr.index;
    std::swap(prev, curr);
  }
}

TEST(SimulatorTest, WrittenHomographyAlignsBackground) {
  ExpectHomographiesMatchBackground(Small("urban"));
  ExpectHomographiesMatchBackground(Small("texture", 3));
}

TEST(SimulatorTest, HomographyStaysExactThroughCameraFaults) {
  for (const char* fault : {"fast_rotation", "zoom", "dropped"}) {
    SimulationOptions o = Small("urban", 2);
    o.fault = fault;
    o.fault_start = 4;
    o.fault_frames = 4;
    ExpectHomographiesMatchBackground(o);
  }
}

TEST(SimulatorTest, SameSeedSameBytesDifferentSeedDifferentScene) {
  auto run = [](int seed) {
    SimulationOptions o = Small("urban", seed);
    o.frames = 8;
    Simulator sim(o);
    std::vector<SimulatedFrame> out;
    SimulatedFrame f;
    while (sim.Next(&f)) {
      out.push_back(f);
      out.back().image = f.image.clone();
    }
    return out;
  };
  const auto a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), 8u);
  ASSERT_EQ(b.size(), 8u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(cv::countNonZero(a[i].image != b[i].image), 0) << "frame " << i;
    EXPECT_EQ(a[i].H_curr_from_prev, b[i].H_curr_from_prev);
    ASSERT_EQ(a[i].objects.size(), b[i].objects.size());
    for (size_t k = 0; k < a[i].objects.size(); ++k) {
      EXPECT_EQ(a[i].objects[k].gt.id, b[i].objects[k].gt.id);
      EXPECT_EQ(a[i].objects[k].gt.box, b[i].objects[k].gt.box);
    }
  }
  cv::Mat diff;
  cv::absdiff(a[0].image, c[0].image, diff);
  EXPECT_GT(cv::mean(diff)[0], 10.0);
  EXPECT_NE(a[3].H_curr_from_prev, c[3].H_curr_from_prev);
}

TEST(SimulatorTest, EveryPresetRendersTexturedFramesAtAnySize) {
  for (SimulationPreset p : AllSimulationPresets()) {
    SimulationOptions o;
    o.preset = std::string(ToString(p));
    o.width = 200;
    o.height = 150;
    o.frames = 3;
    Simulator sim(o);
    SimulatedFrame f;
    int n = 0;
    while (sim.Next(&f)) {
      ++n;
      ASSERT_EQ(f.image.type(), CV_8UC1);
      ASSERT_EQ(f.image.size(), cv::Size(200, 150));
      cv::Scalar mean, stddev;
      cv::meanStdDev(f.image, mean, stddev);
      EXPECT_GT(stddev[0], 4.0) << o.preset;
      for (int i = 0; i < 9; ++i) EXPECT_TRUE(std::isfinite(f.H_curr_from_prev.val[i]));
      for (const auto& obj : f.objects) {
        EXPECT_GE(obj.gt.box.x, 0);
        EXPECT_GE(obj.gt.box.y, 0);
        EXPECT_LE(obj.gt.box.right(), 200);
        EXPECT_LE(obj.gt.box.bottom(), 150);
        EXPECT_GT(obj.gt.visibility, 0);
        EXPECT_LE(obj.gt.visibility, 1);
      }
    }
    EXPECT_EQ(n, 3);
  }
}

TEST(SimulatorTest, BlankFrozenAndCutFaults) {
  auto run = [](const std::string& fault) {
    SimulationOptions o = Small("urban", 4);
    o.frames = 10;
    o.fault = fault;
    o.fault_start = 4;
    o.fault_frames = 3;
    Simulator sim(o);
    std::vector<SimulatedFrame> out;
    SimulatedFrame f;
    while (sim.Next(&f)) {
      out.push_back(f);
      out.back().image = f.image.clone();
    }
    return out;
  };
  const auto black = run("black");
  ASSERT_EQ(black.size(), 10u);
  for (int i = 4; i < 7; ++i) {
    EXPECT_TRUE(black[i].fault);
    EXPECT_EQ(cv::countNonZero(black[i].image), 0);
    EXPECT_TRUE(black[i].objects.empty());
  }
  EXPECT_FALSE(black[7].fault);
  EXPECT_GT(cv::countNonZero(black[7].image), 0);

  const auto uniform = run("uniform");
  cv::Scalar mean, stddev;
  cv::meanStdDev(uniform[5].image, mean, stddev);
  EXPECT_EQ(mean[0], 128);
  EXPECT_EQ(stddev[0], 0);

  const auto frozen = run("frozen");
  for (int i = 4; i < 7; ++i) {
    EXPECT_EQ(cv::countNonZero(frozen[i].image != frozen[3].image), 0);
    EXPECT_EQ(frozen[i].H_curr_from_prev, Homography::eye());
    ASSERT_EQ(frozen[i].objects.size(), frozen[3].objects.size());
    if (!frozen[i].objects.empty()) {
      EXPECT_EQ(frozen[i].objects[0].gt.frame, i);
    }
  }
  // The first fresh frame relates to the frozen content.
  EXPECT_LT(BackgroundError(frozen[6], frozen[7], frozen[7].H_curr_from_prev), 6.0);

  const auto cut = run("cut");
  EXPECT_EQ(cut[4].H_curr_from_prev, Homography::zeros());
  EXPECT_NE(cut[5].H_curr_from_prev, Homography::zeros());
  cv::Mat diff;
  cv::absdiff(cut[3].image, cut[4].image, diff);
  EXPECT_GT(cv::mean(diff)[0], 10.0);
}

TEST(SimulatorTest, BadOptionsThrowNamingTheKey) {
  SimulationOptions o;
  o.preset = "suburb";
  try {
    Simulator sim(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("suburb"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("simulation.preset"), std::string::npos);
  }
  o = SimulationOptions();
  o.width = 5000;
  EXPECT_THROW(Simulator{o}, Error);
  o = SimulationOptions();
  o.fault = "meteor";
  EXPECT_THROW(Simulator{o}, Error);
  o = SimulationOptions();
  o.gsd_m_per_px = 0;
  EXPECT_THROW(Simulator{o}, Error);
}

TEST(SimulatorTest, ObliqueBuildingsStandAboveTheGroundAndHideWhatIsBehindThem) {
  SimulationOptions o;
  o.preset = "oblique";
  o.width = 640;
  o.height = 360;
  o.frames = 20;
  o.gsd_m_per_px = 0.15;
  o.render_labels = true;
  Simulator sim(o);
  SimulatedFrame f, first;
  int with_structures = 0;
  while (sim.Next(&f)) {
    if (f.index == 0) first = f;
    if (!f.structures.empty()) ++with_structures;
    // No vehicle pixel lies inside a building's outline (1 px inside it).
    for (const auto& poly : f.structures) {
      std::vector<cv::Point2f> contour(poly.begin(), poly.end());
      for (int r = 0; r < f.labels.rows; ++r)
        for (int c = 0; c < f.labels.cols; ++c)
          if (f.labels.at<int32_t>(r, c) != 0) {
            ASSERT_LT(cv::pointPolygonTest(contour, cv::Point2f(c, r), true), 1.0);
          }
    }
  }
  EXPECT_EQ(with_structures, o.frames);
  // The ground follows the homography; a roof, nearer the camera, moves
  // further. Over 10 frames the outlines' vertices drift from the chained
  // ground motion by pixels at 150 m altitude (focal 1000 px), and by
  // little with the camera 20 times higher.
  const auto median_drift = [&](double focal_px) {
    SimulationOptions q = o;
    q.focal_px = focal_px;
    q.frames = 11;
    q.render_labels = false;
    Simulator s(q);
    std::vector<SimulatedFrame> frames;
    SimulatedFrame g;
    while (s.Next(&g)) frames.push_back(g);
    Homography H = Homography::eye();
    for (size_t t = 1; t < frames.size(); ++t) H = Normalized(frames[t].H_curr_from_prev * H);
    std::vector<double> drift;
    for (const auto& poly : frames.front().structures)
      for (const cv::Point2d& p : poly) {
        double nearest = INFINITY;
        for (const auto& later : frames.back().structures)
          for (const cv::Point2d& v : later) nearest = std::min(nearest, cv::norm(Apply(H, p) - v));
        drift.push_back(nearest);
      }
    std::sort(drift.begin(), drift.end());
    return drift.empty() ? -1.0 : drift[drift.size() / 2];
  };
  const double low = median_drift(1000), high = median_drift(20000);
  EXPECT_GT(low, 2.0);
  EXPECT_LT(high, 0.5 * low);
  EXPECT_GE(high, 0.0);
}

}  // namespace
}  // namespace aerostack
