// Deterministic top-view aerial video simulator with exact ground truth
// (STYLE.md rule 8). It reproduces the situations of Teutsch,
// Krueger, Beyerer 2017, Sec. 4 and Fig. 13-14 (dense traffic, occlusion by
// trees, parked cars next to moving ones, textured ground, overtaking pairs,
// turning vehicles) in a metric world seen by a moving UAV camera.
//
// World: metres, x right, y down (top view), a bounded square around the
// UAV's circular flight path, so memory stays flat for any number of frames.
// A grid of 4-lane roads (2 lanes per direction, right-hand traffic) with
// traffic-light intersections; vehicles follow lanes with the Intelligent
// Driver Model (acceleration, queues, stopping at red lights), turn on
// quarter-circle arcs, and wrap from the world's far edge back to its near
// edge (never inside the view). Static ground (asphalt, markings, zebra
// crossings, cobblestone, grass, roofs with shadows) is rendered once into a
// world texture; each frame warps it with the camera, then draws vehicles
// (shadow, body, windows/roof), then occluders (tree canopies, power lines,
// bridges), then blur, noise, optional vignetting and JPEG compression.
// Vehicles and occluders are blended by pixel-area coverage
// (antialias_subrows); with hard edges they moved in whole-pixel steps while
// the ground moved smoothly, and the tracker saw power lines and car edges
// jitter against the ground (0.97 spurious motion clusters per frame on
// urban, against 0.1 anti-aliased).
//
// Pixel convention: pixel (c, r) has its centre at (c, r) for homographies and
// polygons (OpenCV's warpPerspective convention); a polygon owns pixel (c, r)
// iff (c, r) lies inside it (half-open on the right/bottom edges). A Box of
// the pixels c0..c1, r0..r1 is (c0, r0, c1-c0+1, r1-r0+1), as cv::boundingRect.
//
// Camera: image_from_world G_t = C * P_t * S_t * R_t * T_t (centre the image,
// small perspective plus the tilt's foreshortening, zoom, yaw, translate to
// the UAV ground point) plus per-frame jitter; H_curr_from_prev = G_t *
// inverse(G_prev), exact for the ground. What stands above the ground (the
// oblique preset's buildings) is seen by a pinhole focal_px * gsd metres up,
// shifted back by altitude * tan(tilt): a point at height h is drawn at
// G_t of the ground point on the ray from the camera through it, so it moves
// against the ground as the camera translates (parallax).
//
// Fault injection (for the reliability tests), active for frames
// [fault_start, fault_start + fault_frames):
//   black / uniform: the image is 0 / 128, objects and labels are empty; the
//     written H is the true world motion G_t * inv(G_prev) (so trackers can
//     coast); the frame after the fault relates to the last frame as usual.
//   cut: at fault_start the camera jumps to the opposite side of its flight
//     loop; that frame's H is all zeros ("no valid relation", the same
//     marking io/homography_io.h uses for unregistered frames). fault_frames
//     is ignored.
//   frozen: the image, objects and labels repeat the last fresh frame and H
//     is the identity (H always relates the delivered images); the first
//     fresh frame after it relates to the frozen content.
//   dropped: fault_frames world steps are skipped before frame fault_start;
//     frame indices stay contiguous, and that frame's H spans the gap.
//   blur: Gaussian blur of fault_blur_sigma_px; H and ground truth unchanged.
//   fast_rotation: the camera yaws an extra fault_rotation_deg_per_frame per
//     frame (the accumulated yaw stays after the fault); H exact.
//   zoom: image scale multiplied by fault_zoom_factor during the fault
//     (sudden zoom in and back out); H exact.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "aerostack/geometry/homography.h"
#include "aerostack/io/ground_truth.h"

namespace aerostack {

class OptionSet;

enum class SimulationPreset {
  kUrban,      // everything below, 10-20 moving vehicles in a 1280x720 view
  kOcclusion,  // many trees and bridges over the roads
  kParked,     // dense parked cars, many touching the lane of moving traffic
  kTexture,    // cobblestone roads and dense markings under traffic
  kOvertake,   // pairs side by side on the two lanes, ~10 km/h apart
  kTurning,    // most vehicles turn at intersections
  kDense,      // ~40 moving vehicles (speed tests)
  kCalm,       // few vehicles on plain asphalt (easy baseline)
  kOblique,    // urban traffic between buildings 12-40 m tall, seen from a
               // camera tilted 35 degrees at 1000 px focal length: the
               // buildings move against the ground (parallax)
};
std::string_view ToString(SimulationPreset p);
bool FromString(std::string_view s, SimulationPreset* p);
// All presets in declaration order.
std::vector<SimulationPreset> AllSimulationPresets();

enum class SimulationFault {
  kNone,
  kBlack,
  kUniform,
  kCut,
  kFrozen,
  kDropped,
  kBlur,
  kFastRotation,
  kZoom
};
std::string_view ToString(SimulationFault f);
bool FromString(std::string_view s, SimulationFault* f);

struct SimulationOptions {
  static constexpr const char* kSection = "simulation";
  // Validated against the preset names; an unknown name throws
  // aerostack::Error naming it (Check()).
  // urban|occlusion|parked|texture|overtake|turning|dense|calm|oblique
  std::string preset = "urban";
  int width = 1280;  // px
  int height = 720;  // px
  int frames = 400;
  int seed = 1;
  double gsd_m_per_px = 0.3;      // ground sampling distance; 0.3 m/px as the paper's sequences
  double fps = 25.0;              // Hz
  double moving_speed_kmh = 5.0;  // objects faster than this go to gt_moving

  // Scene. Negative values take the preset's value.
  double traffic_per_km = -1;        // moving vehicles per km of lane
  double turn_probability = -1;      // chance to turn at each intersection
  double two_wheeler_fraction = -1;  // share of motorcycles/bicycles (do-not-care)
  double parked_per_100m = -1;       // parked vehicles per 100 m of road side
  double trees_per_100m = -1;        // roadside trees per 100 m of road side
  double speed_limit_kmh = 50;       // desired speeds are drawn in [0.6, 1.1] x this (max 60)
  double block_size_m = 130;         // road grid spacing; a guess giving 2-3 roads per view
  double light_cycle_s = 40;         // traffic light period (half per direction); guess
  // overtake: the slower partner's desired speed is the faster's minus this
  // +- 2 km/h (~10 km/h relative speed, as in the paper's overtaking pairs).
  double overtake_relative_kmh = 10;

  // Camera platform.
  double platform_speed_mps = 20;   // UAV ground speed (a small fixed-wing UAV, ~20 m/s)
  double flight_radius_m = 250;     // circular flight path radius; guess
  double rotation_deg_per_s = 1.0;  // slow yaw drift; guess
  double zoom_amplitude = 0.03;     // relative scale oscillation (altitude change); guess
  double zoom_period_s = 30;
  double perspective = 0.01;  // relative scale change from centre to frame edge; guess
  double jitter_px = 0.3;     // per-frame translation jitter (std. dev., px); guess
  // Pinhole camera for what stands above the ground (the oblique preset's
  // buildings): focal length, px (the altitude is focal_px x GSD, so 300 m
  // at 0.3 m/px), and tilt of the optical axis from nadir, degrees (negative
  // = the preset's: 35 for oblique, else 0). The tilt also foreshortens the
  // ground: the image scale falls towards the top by tan(tilt) / focal_px
  // per px.
  double focal_px = 1000;
  double tilt_deg = -1;

  // Sensor.
  // Vehicles and occluders are drawn with their pixel-area coverage, sampled
  // on this many lines per pixel row (a sensor pixel integrates light, so an
  // edge moving 0.2 px moves the image 0.2 px); 0 = hard edges (a pixel takes
  // the colour of the polygon holding its centre, so edges move in whole
  // pixels). The label mask always uses pixel centres.
  int antialias_subrows = 4;
  double blur_sigma_px = 0.7;  // optics blur; guess for a slightly soft sensor
  double noise_sigma = 2.0;    // grey levels, Gaussian; guess
  double vignetting = 0.0;     // relative darkening at the corners; 0 = off
  int jpeg_quality = 90;       // 0 = no compression artefacts; else JPEG quality
  bool render_labels = false;  // fill SimulatedFrame::labels

  // Fault injection (see the header comment).
  std::string fault = "none";  // none|black|uniform|cut|frozen|dropped|blur|fast_rotation|zoom
  int fault_start = 100;
  int fault_frames = 5;
  double fault_blur_sigma_px = 6.0;
  double fault_rotation_deg_per_frame = 3.0;
  double fault_zoom_factor = 1.5;

  void DescribeFields(OptionSet* set);
  void Check() const;
  // Parsed preset / fault (Check() guarantees these succeed).
  SimulationPreset ParsedPreset() const;
  SimulationFault ParsedFault() const;
};

// Ground truth of one object in one frame plus the kinematics tests need.
// gt.box is the axis-aligned box of the body pixels shown (shadow excluded,
// pixels under occluders, later-drawn vehicles or outside the frame removed);
// gt.visibility = visible_pixels / body_pixels, so truncation at the frame
// border counts as hidden. Fully hidden vehicles are not listed.
struct SimulatedObject {
  GtObject gt;  // frame, id, visible body box, consider, class, visibility
  double speed_kmh = 0;
  cv::Point2d velocity_px;                // motion over the ground in current-frame px per frame
  double heading_rad = 0;                 // direction of travel in the image, atan2(vy, vx)
  bool moving = false;                    // speed_kmh > moving_speed_kmh
  std::vector<cv::Point2d> body_polygon;  // full body outline in the image (convex)
  int visible_pixels = 0;                 // body pixels shown in the frame
  int body_pixels = 0;                    // body pixels of the unclipped, unoccluded body
};

struct SimulatedFrame {
  int index = 0;
  cv::Mat image;                // CV_8UC1
  Homography H_curr_from_prev;  // exact; identity for frame 0; see faults above
  // Visible vehicles, moving and static, in drawing order (later ones lie on
  // top of earlier ones).
  std::vector<SimulatedObject> objects;
  // Occluder outlines (convex, image px) drawn above all vehicles.
  std::vector<std::vector<cv::Point2d>> occluders;
  cv::Mat labels;  // CV_32SC1 id of the visible vehicle body per pixel, 0 = none (if requested)
  cv::Matx33d image_from_world;  // metres -> px of this frame's content
  // Outlines (image px, convex) of the buildings that stand above the ground
  // (walls and roof, SimulationPreset::kOblique), drawn above the vehicles.
  std::vector<std::vector<cv::Point2d>> structures;
  bool fault = false;  // a fault was injected into this frame
};

class Simulator {
 public:
  // Throws aerostack::Error for bad options.
  explicit Simulator(const SimulationOptions& options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;
  // Renders the next frame; false after options.frames frames.
  bool Next(SimulatedFrame* frame);
  const SimulationOptions& options() const;
  // Number of simulated vehicles (moving and parked) in the whole world.
  int world_vehicle_count() const;
  // Mean speed of all non-parked vehicles in the world (km/h).
  double mean_traffic_speed_kmh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A whole simulated clip in memory (tests and benchmarks that run several
// pipelines on the same frames).
struct SimulatedClip {
  std::vector<cv::Mat> frames;
  std::vector<std::vector<GtObject>> moving;  // moving vehicles' ground truth per frame
  std::vector<Homography> H_true;             // exact H_curr_from_prev per frame
  std::vector<bool> fault;                    // a fault was injected into the frame
};
SimulatedClip RenderClip(const SimulationOptions& options);

}  // namespace aerostack
