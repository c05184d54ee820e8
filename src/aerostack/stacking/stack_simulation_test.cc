// Stacking on the simulator (simulation/simulator.h): a moving camera,
// textured roads and real traffic. Motion vectors are built from the exact
// ground truth (fixed body points of every moving, fully visible vehicle and
// its known velocity), masters are started from the true boxes, so the test
// checks the stacking stage alone against the simulator's truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "aerostack/simulation/simulator.h"
#include "aerostack/stacking/stack_manager.h"
#include "aerostack/testing/motion_frames.h"

namespace aerostack {
namespace {

struct BodyFrame {
  cv::Point2d centre;
  double heading = 0, length = 0, width = 0;
};

BodyFrame Body(const SimulatedObject& o) {
  const OrientedBox box = OrientedBoundingBox(o.body_polygon, o.heading_rad);
  return {box.center, o.heading_rad, box.length, box.width};
}

// Variance along the motion (down each stack column), averaged over the
// columns beside the vehicle: stacking blurs the ground along the motion, so
// dashed markings and cobblestones flatten out, while structures parallel to
// the motion (lane lines, kerbs) are constant along a column either way.
double AlongMotionVariance(const cv::Mat& img, const cv::Mat& valid) {
  const int cx = img.cols / 2, cy = img.rows / 2;
  double sum = 0;
  int columns = 0;
  for (int u = cx - 30; u < cx + 30; ++u) {
    if (std::abs(u - cx) < 8) continue;  // the vehicle (~6 px wide) and a margin
    double s = 0, s2 = 0;
    int n = 0;
    for (int v = cy - 40; v < cy + 40; ++v) {
      if (valid.at<uint8_t>(v, u) == 0) continue;
      const double g = img.at<uint8_t>(v, u);
      s += g;
      s2 += g * g;
      ++n;
    }
    if (n < 60) continue;
    sum += s2 / n - (s / n) * (s / n);
    ++columns;
  }
  return columns > 20 ? sum / columns : -1;
}

TEST(StackSimulationTest, StacksFollowVehiclesAndBlurTheTexturedRoad) {
  SimulationOptions sim;
  sim.preset = "texture";
  sim.width = 800;
  sim.height = 450;
  sim.frames = 45;
  sim.seed = 2;
  Simulator simulator(sim);
  StackManager manager(StackingOptions{});
  SimulatedFrame frame;
  MotionFrame motion;
  std::map<int, cv::Point2d> body_offsets;  // master id -> (along, across) at its start
  while (simulator.Next(&frame)) {
    motion = testing::MotionFrameFromGroundTruth(frame);
    manager.Update(frame.image, motion);
    std::vector<Detection> boxes;
    for (const SimulatedObject& o : frame.objects) {
      if (!testing::UsableForMotion(o)) continue;
      Detection d;
      d.box = o.gt.box;
      boxes.push_back(d);
    }
    manager.InitializeFromDetections(boxes, motion);
    // Each new master's offset in its vehicle's body frame (the box centre is
    // within about a pixel of the body centre; the offset must stay fixed).
    for (const MasterInfo& m : manager.masters()) {
      if (body_offsets.count(m.id)) continue;
      for (const SimulatedObject& o : frame.objects) {
        if (o.gt.id != static_cast<int>(m.track_ids.front() / 100)) continue;
        const BodyFrame b = Body(o);
        const cv::Point2d d(std::cos(b.heading), std::sin(b.heading)), n(-d.y, d.x);
        const cv::Point2d r = m.position - b.centre;
        body_offsets[m.id] = {r.dot(d), r.dot(n)};
      }
    }
  }
  std::map<int, const SimulatedObject*> objects;
  for (const SimulatedObject& o : frame.objects) objects[o.gt.id] = &o;
  int checked = 0;
  double ratio_sum = 0;
  // The suitable stacks of every motion cluster of the last frame.
  std::vector<SearchPatch> suitable, patches;
  for (size_t c = 0; c < motion.clusters.size(); ++c) {
    manager.SuitablePatches(motion, static_cast<int>(c), &patches);
    for (const SearchPatch& p : patches) {
      // A vehicle's own cluster holds its master: one patch per cluster.
      ASSERT_EQ(manager.MasterOfTrack(motion.vectors[motion.clusters[c].members[0]].track_id),
                p.stack_id);
      suitable.push_back(p);
    }
  }
  for (const SearchPatch& patch : suitable) {
    const MasterInfo& m = *manager.FindMaster(patch.stack_id);
    ASSERT_GT(m.stack_height, 25);
    // The master's vehicle: every related vector is a body point of it.
    const int id = static_cast<int>(m.track_ids.front() / 100);
    for (int64_t t : m.track_ids) ASSERT_EQ(t / 100, id);
    ASSERT_TRUE(objects.count(id));
    const BodyFrame body = Body(*objects[id]);
    // Carried along by the rigid body points through the camera motion: the
    // same place on the body as when it started.
    ASSERT_TRUE(body_offsets.count(m.id));
    const cv::Point2d d(std::cos(body.heading), std::sin(body.heading)), across(-d.y, d.x);
    const cv::Point2d expected =
        body.centre + body_offsets[m.id].x * d + body_offsets[m.id].y * across;
    EXPECT_LT(cv::norm(m.position - expected), 0.2) << "vehicle " << id;
    EXPECT_LT(cv::norm(m.position - body.centre), 1.5) << "vehicle " << id;
    EXPECT_LT(std::abs(WrapAngle(m.direction_rad - body.heading)), 0.02) << "vehicle " << id;
    const cv::Mat stacked = patch.image;
    // One layer of the current frame, sampled the same way.
    ImageStack single(StackArrangement::kCircularMedian, stacked.cols, stacked.rows, 1);
    single.AddLayer(frame.image, m.image_from_stack);
    const cv::Mat current = single.Stacked();
    const cv::Mat valid = single.StackedValid() & patch.valid;
    const double stacked_var = AlongMotionVariance(stacked, valid);
    const double current_var = AlongMotionVariance(current, valid);
    if (stacked_var < 0 || current_var < 50) continue;  // too little road texture around
    // The vehicle itself stays as in the current frame.
    double diff = 0;
    int n = 0;
    const int cx = stacked.cols / 2, cy = stacked.rows / 2;
    for (int v = cy - 5; v < cy + 5; ++v) {
      for (int u = cx - 2; u < cx + 2; ++u) {
        diff += std::abs(stacked.at<uint8_t>(v, u) - current.at<uint8_t>(v, u));
        ++n;
      }
    }
    EXPECT_LT(diff / n, 12.0) << "vehicle " << id;
    ratio_sum += stacked_var / current_var;
    ++checked;
  }
  ASSERT_GE(checked, 2) << "too few long-lived vehicles in the simulated sequence";
  // Measured 0.04 and 0.53 for the two vehicles of this seed (the second has
  // a neighbour at nearly its speed, which blurs slowly).
  EXPECT_LT(ratio_sum / checked, 0.5);
}

}  // namespace
}  // namespace aerostack
