// Test and benchmark helper (no algorithm): runs MotionDetector on a
// simulated sequence and scores it against the simulator's exact ground
// truth (the acceptance figures of motion detection).
//
//  * Registration: per registered frame the largest distance between the
//    four image corners mapped by the estimated and the exact
//    H_curr_from_prev; unregistered frames (frame 0 excluded).
//  * Motion clusters: a (vehicle, frame) pair is eligible if the vehicle is
//    a car-like object to consider, moving at >= min_eval_speed_kmh with
//    visibility >= 0.5, and was present and moving in each of the previous
//    5 frames. It is found if a motion cluster has >= 3 members inside the
//    vehicle's box padded by 2 px ("belongs to" the vehicle). Recall is
//    reported for >= 10 km/h and by speed band (5-15, 15-30, 30-60 km/h).
//    A cluster whose box overlaps no moving object's box (any class) is
//    spurious. Split: an eligible pair with >= 2 clusters belonging to it.
//    Merge: a cluster belonging to >= 2 moving vehicles.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "aerostack/motion/motion_detector.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/timer.h"

namespace aerostack::testing {

struct MotionScore {
  int frames = 0;
  int unregistered = 0;
  std::vector<double> corner_errors;  // px, registered frames
  int eligible10 = 0, found10 = 0;    // >= 10 km/h
  int band_eligible[3] = {0, 0, 0}, band_found[3] = {0, 0, 0};
  int spurious = 0, clusters = 0;
  int splits = 0, merges = 0, belonging_clusters = 0;
  double median_residual_sum = 0;
  double tracked_sum = 0, inlier_sum = 0;  // over registered frames
  double ms = 0;  // detector time, all frames

  double Percentile(double q) const {
    if (corner_errors.empty()) return 0;
    std::vector<double> v = corner_errors;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
  }
  double Recall10() const { return eligible10 ? static_cast<double>(found10) / eligible10 : 1.0; }
  double SpuriousPerFrame() const { return frames ? static_cast<double>(spurious) / frames : 0; }
  void Print(const std::string& name) const {
    std::printf(
        "%s: %d frames, unregistered %d, H corner error median %.4f p99 %.4f max %.4f px, mean "
        "median inlier residual %.3f px, %.0f tracked features and %.0f homography inliers per "
        "frame, detector %.1f ms/frame\n",
        name.c_str(), frames, unregistered, Percentile(0.5), Percentile(0.99), Percentile(1.0),
        median_residual_sum / std::max(1, frames - unregistered),
        tracked_sum / std::max(1, frames - unregistered),
        inlier_sum / std::max(1, frames - unregistered), ms / std::max(1, frames));
    std::printf(
        "%s: recall (>= 10 km/h, vis >= 0.5, moving >= 5 frames) %d/%d = %.4f; spurious "
        "clusters %.3f/frame (%d of %d); split rate %.4f; merge rate %.4f\n",
        name.c_str(), found10, eligible10, Recall10(), SpuriousPerFrame(), spurious, clusters,
        eligible10 ? static_cast<double>(splits) / eligible10 : 0.0,
        belonging_clusters ? static_cast<double>(merges) / belonging_clusters : 0.0);
    const char* bands[3] = {"5-15", "15-30", "30-60"};
    for (int b = 0; b < 3; ++b) {
      std::printf("%s: recall %s km/h %d/%d = %.4f\n", name.c_str(), bands[b], band_found[b],
                  band_eligible[b],
                  band_eligible[b] ? static_cast<double>(band_found[b]) / band_eligible[b] : 1.0);
    }
  }
};

inline double CornerDistance(const Homography& A, const Homography& B, int w, int h) {
  const auto a = MappedCorners(A, w, h);
  const auto b = MappedCorners(B, w, h);
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
  return worst;
}

inline bool CarLike(ObjectClass c) {
  return c == ObjectClass::kCar || c == ObjectClass::kVan || c == ObjectClass::kTruck ||
         c == ObjectClass::kBus;
}

inline MotionScore ScoreSimulation(const SimulationOptions& sim_options,
                                   const RegistrationOptions& reg, const MotionOptions& motion) {
  Simulator sim(sim_options);
  MotionDetector detector(reg, motion, sim_options.gsd_m_per_px, sim_options.fps);
  MotionScore score;
  std::map<int, int> moving_run;  // id -> consecutive previous frames present and moving
  SimulatedFrame frame;
  MotionFrame out;
  while (sim.Next(&frame)) {
    Stopwatch watch;
    detector.Process(frame.image, &out);
    score.ms += watch.ElapsedMs();
    ++score.frames;
    if (frame.index > 0) {
      if (out.registered) {
        score.corner_errors.push_back(CornerDistance(out.H_curr_from_prev, frame.H_curr_from_prev,
                                                     frame.image.cols, frame.image.rows));
        score.median_residual_sum += out.median_residual_px;
        score.tracked_sum += out.tracked_features;
        score.inlier_sum += out.homography_inliers;
      } else {
        ++score.unregistered;
      }
    }
    // Members of each cluster inside each moving object's padded box.
    std::vector<std::vector<int>> inside(out.clusters.size());
    std::vector<const SimulatedObject*> moving;
    for (const auto& o : frame.objects)
      if (o.moving) moving.push_back(&o);
    for (size_t c = 0; c < out.clusters.size(); ++c) {
      inside[c].assign(moving.size(), 0);
      bool overlaps = false;
      for (size_t k = 0; k < moving.size(); ++k) {
        const Box box = Pad(moving[k]->gt.box, 2.0);
        overlaps |= IntersectionArea(out.clusters[c].box, box) > 0;
        for (int m : out.clusters[c].members) inside[c][k] += box.Contains(out.vectors[m].position);
      }
      ++score.clusters;
      score.spurious += !overlaps;
      int owners = 0;
      for (size_t k = 0; k < moving.size(); ++k)
        owners += CarLike(moving[k]->gt.object_class) && inside[c][k] >= 3;
      score.belonging_clusters += owners >= 1;
      score.merges += owners >= 2;
    }
    std::map<int, int> next_run;
    for (size_t k = 0; k < moving.size(); ++k) {
      const SimulatedObject& o = *moving[k];
      const int run = moving_run.count(o.gt.id) ? moving_run[o.gt.id] : 0;
      next_run[o.gt.id] = run + 1;
      if (!o.gt.consider || !CarLike(o.gt.object_class) || o.gt.visibility < 0.5 || run < 5 ||
          o.speed_kmh < 5.0) {
        continue;
      }
      int owning = 0;
      for (size_t c = 0; c < out.clusters.size(); ++c) owning += inside[c][k] >= 3;
      const bool found = owning >= 1;
      const int band = o.speed_kmh < 15 ? 0 : o.speed_kmh < 30 ? 1 : 2;
      if (o.speed_kmh < 60) {
        ++score.band_eligible[band];
        score.band_found[band] += found;
      }
      if (o.speed_kmh >= 10) {
        ++score.eligible10;
        score.found10 += found;
        score.splits += owning >= 2;
      }
    }
    moving_run.swap(next_run);
  }
  return score;
}

}  // namespace aerostack::testing
