// API CONTRACT (written before the implementation; the simulation stage owns
// and may extend it): a deterministic top-view aerial video simulator with
// exact ground truth.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aerostack/geometry/homography.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

class OptionSet;

struct SimulationOptions {
  static constexpr const char* kSection = "simulation";
  std::string preset = "urban";  // urban|occlusion|parked|texture|overtake|turning|dense|calm
  int width = 1280;
  int height = 720;
  int frames = 400;
  int seed = 1;
  double gsd_m_per_px = 0.3;
  double fps = 25.0;
  double moving_speed_kmh = 5.0;  // objects faster than this go to gt_moving
  // ... scene, camera, sensor and fault-injection options
  void DescribeFields(OptionSet* set);
  void Check() const;
};

// Ground truth of one object in one frame plus the kinematics tests need.
struct SimulatedObject {
  GtObject gt;                 // frame, id, visible body box, consider, class, visibility
  double speed_kmh = 0;
  cv::Point2d velocity_px;     // image-plane velocity of the body centre, px/frame
  double heading_rad = 0;      // direction of travel in the image
  bool moving = false;         // speed_kmh > moving_speed_kmh
};

struct SimulatedFrame {
  int index = 0;
  cv::Mat image;               // CV_8UC1
  Homography H_curr_from_prev; // exact; identity for frame 0
  std::vector<SimulatedObject> objects;  // visible vehicles, moving and static
  cv::Mat labels;              // CV_32SC1 id of the visible vehicle body per pixel, 0 = none (if requested)
};

class Simulator {
 public:
  explicit Simulator(const SimulationOptions& options);
  ~Simulator();
  // Renders the next frame; false after options.frames frames.
  bool Next(SimulatedFrame* frame);
};

}  // namespace aerostack
