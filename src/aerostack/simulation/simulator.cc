#include "aerostack/simulation/simulator.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostack/geometry/box.h"
#include "aerostack/simulation/raster.h"
#include "aerostack/simulation/world.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {
namespace {

constexpr double kPi = std::numbers::pi;

constexpr std::pair<SimulationPreset, const char*> kPresetNames[] = {
    {SimulationPreset::kUrban, "urban"},       {SimulationPreset::kOcclusion, "occlusion"},
    {SimulationPreset::kParked, "parked"},     {SimulationPreset::kTexture, "texture"},
    {SimulationPreset::kOvertake, "overtake"}, {SimulationPreset::kTurning, "turning"},
    {SimulationPreset::kDense, "dense"},       {SimulationPreset::kCalm, "calm"},
    {SimulationPreset::kOblique, "oblique"},
};
constexpr std::pair<SimulationFault, const char*> kFaultNames[] = {
    {SimulationFault::kNone, "none"},       {SimulationFault::kBlack, "black"},
    {SimulationFault::kUniform, "uniform"}, {SimulationFault::kCut, "cut"},
    {SimulationFault::kFrozen, "frozen"},   {SimulationFault::kDropped, "dropped"},
    {SimulationFault::kBlur, "blur"},       {SimulationFault::kFastRotation, "fast_rotation"},
    {SimulationFault::kZoom, "zoom"},
};

template <typename E, size_t N>
std::string Choices(const std::pair<E, const char*> (&names)[N]) {
  std::string out;
  for (const auto& [e, name] : names) {
    if (!out.empty()) out += '|';
    out += name;
  }
  return out;
}

uint64_t SplitMix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

cv::Matx33d Translation(double x, double y) { return {1, 0, x, 0, 1, y, 0, 0, 1}; }

}  // namespace

std::string_view ToString(SimulationPreset p) {
  for (const auto& [e, name] : kPresetNames)
    if (e == p) return name;
  return "urban";
}
bool FromString(std::string_view s, SimulationPreset* p) {
  for (const auto& [e, name] : kPresetNames)
    if (s == name) {
      *p = e;
      return true;
    }
  return false;
}
std::vector<SimulationPreset> AllSimulationPresets() {
  std::vector<SimulationPreset> out;
  for (const auto& [e, name] : kPresetNames) out.push_back(e);
  return out;
}
std::string_view ToString(SimulationFault f) {
  for (const auto& [e, name] : kFaultNames)
    if (e == f) return name;
  return "none";
}
bool FromString(std::string_view s, SimulationFault* f) {
  for (const auto& [e, name] : kFaultNames)
    if (s == name) {
      *f = e;
      return true;
    }
  return false;
}

void SimulationOptions::DescribeFields(OptionSet* set) {
  set->Add("preset", &preset, "scene preset: " + Choices(kPresetNames));
  set->Add("width", &width, "frame width in px (up to 3840)", Range{16, 3840});
  set->Add("height", &height, "frame height in px (up to 2160)", Range{16, 2160});
  set->Add("frames", &frames, "number of frames to render", Range{1, 1e9});
  set->Add("seed", &seed, "random seed; the same seed gives the same bytes", Range{0, 2147483647});
  set->Add("gsd_m_per_px", &gsd_m_per_px, "ground sampling distance in m/px", Range{0.02, 2.0});
  set->Add("fps", &fps, "frame rate in Hz", Range{1, 240});
  set->Add("moving_speed_kmh", &moving_speed_kmh,
           "vehicles faster than this (km/h) are 'moving' (gt_moving.txt)", Range{0, 100});
  set->Add("traffic_per_km", &traffic_per_km,
           "moving vehicles per km of lane; negative = preset value", Range{-1, 60});
  set->Add("turn_probability", &turn_probability,
           "chance to turn at each intersection; negative = preset value", Range{-1, 1});
  set->Add("two_wheeler_fraction", &two_wheeler_fraction,
           "share of motorcycles and bicycles (do-not-care); negative = preset value",
           Range{-1, 1});
  set->Add("parked_per_100m", &parked_per_100m,
           "parked vehicles per 100 m of road side; negative = preset value", Range{-1, 15});
  set->Add("trees_per_100m", &trees_per_100m,
           "roadside trees per 100 m of road side; negative = preset value", Range{-1, 12.5});
  set->Add("speed_limit_kmh", &speed_limit_kmh,
           "desired speeds are drawn in [0.6, 1.1] x this, capped at 60 km/h", Range{5, 60});
  set->Add("overtake_relative_kmh", &overtake_relative_kmh,
           "overtake: the partner's desired speed is this (+- 2) km/h below the overtaker's",
           Range{2, 60});
  set->Add("block_size_m", &block_size_m, "road grid spacing in m", Range{60, 500});
  set->Add("light_cycle_s", &light_cycle_s, "traffic light period in s (half per direction)",
           Range{10, 300});
  set->Add("platform_speed_mps", &platform_speed_mps, "UAV ground speed in m/s", Range{0, 60});
  set->Add("flight_radius_m", &flight_radius_m, "radius of the UAV's circular path in m",
           Range{50, 2000});
  set->Add("rotation_deg_per_s", &rotation_deg_per_s, "slow camera yaw rate in deg/s",
           Range{-30, 30});
  set->Add("zoom_amplitude", &zoom_amplitude,
           "relative image scale oscillation from altitude change", Range{0, 0.3});
  set->Add("zoom_period_s", &zoom_period_s, "period of the scale oscillation in s", Range{1, 1000});
  set->Add("perspective", &perspective,
           "relative scale change from the image centre to its edge (tilt)", Range{0, 0.1});
  set->Add("jitter_px", &jitter_px, "per-frame camera translation jitter (std. dev., px)",
           Range{0, 10});
  set->Add("focal_px", &focal_px,
           "focal length in px: altitude = focal_px x GSD (parallax of tall buildings)",
           Range{100, 20000});
  set->Add("tilt_deg", &tilt_deg,
           "camera tilt from nadir in degrees; negative = preset value (oblique 35, else 0)",
           Range{-1, 60});
  set->Add("antialias_subrows", &antialias_subrows,
           "anti-aliasing of vehicles and occluders: sample lines per pixel row, 0 = hard edges",
           Range{0, 16});
  set->Add("blur_sigma_px", &blur_sigma_px, "Gaussian optics blur in px; 0 = off", Range{0, 5});
  set->Add("noise_sigma", &noise_sigma, "Gaussian sensor noise in grey levels", Range{0, 40});
  set->Add("vignetting", &vignetting, "relative darkening at the image corners; 0 = off",
           Range{0, 0.8});
  set->Add("jpeg_quality", &jpeg_quality, "JPEG quality per frame; 0 = no compression",
           Range{0, 100});
  set->Add("render_labels", &render_labels, "fill the per-pixel vehicle id mask");
  set->Add("fault", &fault, "injected fault: " + Choices(kFaultNames));
  set->Add("fault_start", &fault_start, "first frame of the fault", Range{0, 1e9});
  set->Add("fault_frames", &fault_frames, "number of frames the fault lasts", Range{1, 1e6});
  set->Add("fault_blur_sigma_px", &fault_blur_sigma_px, "blur of the 'blur' fault in px",
           Range{0.5, 50});
  set->Add("fault_rotation_deg_per_frame", &fault_rotation_deg_per_frame,
           "extra yaw per frame of the 'fast_rotation' fault in degrees", Range{-45, 45});
  set->Add("fault_zoom_factor", &fault_zoom_factor,
           "image scale factor of the 'zoom' fault (>1 zooms in)", Range{0.5, 4});
}

void SimulationOptions::Check() const {
  CheckFields(*this);
  SimulationPreset p;
  if (!FromString(preset, &p))
    throw Error(fmt::format("simulation.preset = \"{}\": unknown preset, expected one of {}",
                            preset, Choices(kPresetNames)));
  SimulationFault f;
  if (!FromString(fault, &f))
    throw Error(fmt::format("simulation.fault = \"{}\": unknown fault, expected one of {}", fault,
                            Choices(kFaultNames)));
}

SimulationPreset SimulationOptions::ParsedPreset() const {
  SimulationPreset p = SimulationPreset::kUrban;
  FromString(preset, &p);
  return p;
}
SimulationFault SimulationOptions::ParsedFault() const {
  SimulationFault f = SimulationFault::kNone;
  FromString(fault, &f);
  return f;
}

// ---------------------------------------------------------------------------

struct Simulator::Impl {
  SimulationOptions o;
  SimulationFault fault = SimulationFault::kNone;
  double dt = 0.04;
  std::unique_ptr<simulation::World> world;
  simulation::SceneParams scene;
  // This frame's camera for points above the ground: the ground point below
  // it (world m) and its altitude (m); see Camera().
  cv::Point2d nadir;
  double altitude_m = 0;
  simulation::Rng camera_rng{0};
  simulation::Rng sensor_rng{0};
  cv::Point2d loop_center;
  double loop_phase0 = 0, yaw0 = 0, zoom_phase = 0, persp_phase_x = 0, persp_phase_y = 0;
  double cut_phase = 0, fault_yaw = 0;

  long long step = 0;  // world steps done
  int delivered = 0;   // frames delivered
  cv::Matx33d G_prev;  // image_from_world of the last delivered content
  bool have_prev = false;

  // Buffers reused across frames.
  cv::Mat image, labels, noise_bank, vignette_gain, last_image, last_labels;
  std::vector<uchar> jpeg_buffer;
  std::vector<SimulatedObject> last_objects;
  std::vector<std::vector<cv::Point2d>> last_occluders, last_structures;
  cv::Mat roof_patch;
  std::vector<std::pair<double, int>> building_order;  // painter's order of DrawBuildings
  std::vector<cv::Point2d> outline_world, outline_img, scratch;
  std::vector<float> coverage;
  std::vector<simulation::Occluder::Detail> details;
  std::vector<int> drawn;
  std::vector<std::vector<cv::Point2d>> drawn_polygons;
  uint8_t shadow_lut[256];

  bool InFault(int frame) const {
    return fault != SimulationFault::kNone && frame >= o.fault_start &&
           frame < o.fault_start + o.fault_frames;
  }

  cv::Matx33d Camera(double t, int frame) {
    const double radius = o.flight_radius_m;
    const double omega = o.platform_speed_mps / radius;
    const double phase = loop_phase0 + omega * t + cut_phase;
    const cv::Point2d c = loop_center + radius * cv::Point2d(std::cos(phase), std::sin(phase));
    const double yaw = yaw0 + o.rotation_deg_per_s * kPi / 180 * t + fault_yaw;
    double scale = 1 + o.zoom_amplitude * std::sin(2 * kPi * t / o.zoom_period_s + zoom_phase);
    if (fault == SimulationFault::kZoom && InFault(frame)) scale *= o.fault_zoom_factor;
    const double k = scale / o.gsd_m_per_px;
    const double half_w = 0.5 * o.width, half_h = 0.5 * o.height;
    const double tan_tilt = std::tan(scene.camera_tilt_deg * kPi / 180);
    const double px = o.perspective * std::sin(2 * kPi * t / 23.0 + persp_phase_x) / half_w;
    const double py = o.perspective * std::cos(2 * kPi * t / 29.0 + persp_phase_y) / half_h -
                      tan_tilt / o.focal_px;
    const double jx = o.jitter_px * camera_rng.Normal(), jy = o.jitter_px * camera_rng.Normal();
    const double cs = std::cos(-yaw), sn = std::sin(-yaw);
    const cv::Matx33d rotate_scale(k * cs, -k * sn, 0, k * sn, k * cs, 0, 0, 0, 1);
    const cv::Matx33d perspective(1, 0, 0, 0, 1, 0, px, py, 1);
    // The camera sits focal_px image px above the ground point at the image
    // centre, i.e. focal_px * gsd / scale metres, shifted back by
    // altitude * tan(tilt) against the image's up direction.
    altitude_m = o.focal_px * o.gsd_m_per_px / scale;
    const cv::Point2d down_world(sn, cs);  // image +y in the world (rotate_scale^T (0, 1))
    nadir = c + altitude_m * tan_tilt * down_world;
    return Translation(0.5 * (o.width - 1), 0.5 * (o.height - 1)) * perspective *
           Translation(jx, jy) * rotate_scale * Translation(-c.x, -c.y);
  }

  void Render(const cv::Matx33d& G, int frame_index, std::vector<SimulatedObject>* objects,
              std::vector<std::vector<cv::Point2d>>* occluders,
              std::vector<std::vector<cv::Point2d>>* structures);
  void Sensor(bool strong_blur);

  // Where a point `height` metres above the world point p appears: the
  // ground point on the ray from the camera through it, in world metres.
  cv::Point2d GroundImageOf(const cv::Point2d& p, double height) const {
    return nadir + (p - nadir) * (altitude_m / (altitude_m - height));
  }
  // Raises the world's buildings (SceneParams::tall_buildings): the walls
  // that face the camera, with rows of windows, then the roof, the ground
  // texture of the footprint mapped to the roof's height. Each building's
  // outline goes to *structures and is cleared from the label mask.
  template <typename Fill, typename Label>
  void DrawBuildings(const cv::Matx33d& G, const cv::Rect2d& view, Fill&& fill, Label&& label,
                     std::vector<std::vector<cv::Point2d>>* structures);
};

template <typename Fill, typename Label>
void Simulator::Impl::DrawBuildings(const cv::Matx33d& G, const cv::Rect2d& view, Fill&& fill,
                                    Label&& label,
                                    std::vector<std::vector<cv::Point2d>>* structures) {
  const int W = o.width, H = o.height;
  const double ppm = world->px_per_m();
  const auto grey_of = [](double v) { return static_cast<uint8_t>(std::clamp(v, 0.0, 255.0)); };
  // Painter's order: a building nearer the nadir leans over the ones behind it.
  const auto& buildings = world->buildings();
  const auto centre_of = [](const cv::Rect2d& f) {
    return cv::Point2d(f.x + 0.5 * f.width, f.y + 0.5 * f.height);
  };
  building_order.clear();
  for (int i = 0; i < static_cast<int>(buildings.size()); ++i) {
    const cv::Point2d d = centre_of(buildings[i].footprint) - nadir;
    building_order.emplace_back(-(d.x * d.x + d.y * d.y), i);
  }
  std::sort(building_order.begin(), building_order.end());
  std::vector<cv::Point2d>& poly = outline_img;
  for (const auto& [unused, index] : building_order) {
    const simulation::Building& b = buildings[index];
    if (b.height_m >= 0.9 * altitude_m) continue;
    const cv::Rect2d& f = b.footprint;
    const cv::Point2d base[4] = {
        {f.x, f.y}, {f.x + f.width, f.y}, {f.x + f.width, f.y + f.height}, {f.x, f.y + f.height}};
    cv::Point2d roof[4];
    scratch.clear();  // base and roof corners, world m
    for (int i = 0; i < 4; ++i) {
      roof[i] = GroundImageOf(base[i], b.height_m);
      scratch.push_back(base[i]);
      scratch.push_back(roof[i]);
    }
    const Box bounds = BoundingBox(scratch);
    if ((cv::Rect2d(bounds.x, bounds.y, bounds.w, bounds.h) & view).area() <= 0) continue;

    const cv::Point2d centre = centre_of(f);
    for (int i = 0; i < 4; ++i) {
      const cv::Point2d a = base[i], e = base[(i + 1) % 4] - base[i];
      const auto side = [&](const cv::Point2d& p) { return e.cross(p - a); };
      if (side(nadir) * side(centre) >= 0) continue;  // the wall faces away from the camera
      const double length = std::hypot(e.x, e.y);
      const cv::Point2d u = e / length;
      // A wall point `along` metres from corner i at `z` metres height.
      const auto at = [&](double along, double z) {
        return Apply(G, GroundImageOf(a + u * along, z));
      };
      poly = {at(0, 0), at(length, 0), at(length, b.height_m), at(0, b.height_m)};
      const uint8_t grey = std::abs(e.x) > std::abs(e.y) ? b.wall_grey : grey_of(b.wall_grey * 0.8);
      fill(poly, grey);
      label(poly, 0);
      // Windows 1.4 x 1.4 m, 3 m apart along the wall, one row per 3.2 m floor.
      const uint8_t glass = grey_of(grey * 0.45);
      for (double z = 1.0; z + 1.4 < b.height_m - 0.5; z += 3.2)
        for (double s0 = 0.9; s0 + 1.4 < length - 0.5; s0 += 3.0) {
          poly = {at(s0, z), at(s0 + 1.4, z), at(s0 + 1.4, z + 1.4), at(s0, z + 1.4)};
          fill(poly, glass);
        }
    }

    // Roof: the footprint's texture seen at the roof's height.
    poly.assign(roof, roof + 4);
    for (cv::Point2d& q : poly) q = Apply(G, q);
    const Box rb = BoundingBox(poly);
    const int c0 = std::max(0, static_cast<int>(std::floor(rb.x)) - 1);
    const int r0 = std::max(0, static_cast<int>(std::floor(rb.y)) - 1);
    const int c1 = std::min(W, static_cast<int>(std::ceil(rb.right())) + 2);
    const int r1 = std::min(H, static_cast<int>(std::ceil(rb.bottom())) + 2);
    if (c1 > c0 && r1 > r0) {
      // texture px -> world m -> raised ground point -> image px -> patch px.
      const double k = altitude_m / (altitude_m - b.height_m);
      const cv::Matx33d raise(k, 0, (1 - k) * nadir.x, 0, k, (1 - k) * nadir.y, 0, 0, 1);
      const cv::Matx33d patch_from_texture =
          Translation(-c0, -r0) * G * raise * cv::Matx33d(1 / ppm, 0, 0, 0, 1 / ppm, 0, 0, 0, 1);
      cv::warpPerspective(world->texture(), roof_patch, cv::Mat(patch_from_texture),
                          cv::Size(c1 - c0, r1 - r0), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      const int subrows = std::max(1, o.antialias_subrows);
      simulation::RasterizeConvexCoverage(
          poly, W, H, subrows, &coverage, [&](int r, int cs, int ce, const float* cov) {
            uint8_t* row = image.ptr<uint8_t>(r);
            const uint8_t* src = roof_patch.ptr<uint8_t>(std::clamp(r - r0, 0, r1 - r0 - 1));
            for (int c = cs; c < ce; ++c) {
              const float from = src[std::clamp(c - c0, 0, c1 - c0 - 1)];
              row[c] = static_cast<uint8_t>(row[c] + cov[c - cs] * (from - row[c]) + 0.5f);
            }
          });
      label(poly, 0);
    }
    for (cv::Point2d& q : scratch) q = Apply(G, q);
    structures->push_back(simulation::ConvexHull(scratch));
  }
}

Simulator::Simulator(const SimulationOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  Impl& s = *impl_;
  s.o = options;
  s.fault = options.ParsedFault();
  s.dt = 1.0 / options.fps;
  const uint64_t base = SplitMix(static_cast<uint64_t>(options.seed) + 0x5EED);
  simulation::Rng world_rng(SplitMix(base ^ 1));
  s.camera_rng = simulation::Rng(SplitMix(base ^ 2));
  s.sensor_rng = simulation::Rng(SplitMix(base ^ 3));

  // The world holds the flight circle plus the largest footprint the camera
  // can see (zoomed out, tilted), so its border is never in view.
  double min_scale = 1 - options.zoom_amplitude;
  if (s.fault == SimulationFault::kZoom) min_scale *= std::min(1.0, options.fault_zoom_factor);
  s.scene = simulation::ResolveScene(options);
  const double tilt_spread =
      std::tan(s.scene.camera_tilt_deg * kPi / 180) * 0.5 * options.height / options.focal_px;
  const double half_diag_m = 0.5 * std::hypot(options.width, options.height) *
                                 options.gsd_m_per_px / min_scale *
                                 (1 + 3 * (options.perspective + tilt_spread)) +
                             5 * options.jitter_px * options.gsd_m_per_px;
  const double size_m = 2 * (options.flight_radius_m + half_diag_m + 40);
  s.world = std::make_unique<simulation::World>(options, s.scene, size_m,
                                                1.0 / options.gsd_m_per_px, &world_rng);
  s.loop_center = cv::Point2d(0.5 * size_m, 0.5 * size_m);
  s.loop_phase0 = s.camera_rng.Uniform(0, 2 * kPi);
  s.yaw0 = s.camera_rng.Uniform(-kPi, kPi);
  s.zoom_phase = s.camera_rng.Uniform(0, 2 * kPi);
  s.persp_phase_x = s.camera_rng.Uniform(0, 2 * kPi);
  s.persp_phase_y = s.camera_rng.Uniform(0, 2 * kPi);

  const int margin = 64;
  s.noise_bank.create(options.height + margin, options.width + margin, CV_8SC1);
  for (int r = 0; r < s.noise_bank.rows; ++r) {
    int8_t* row = s.noise_bank.ptr<int8_t>(r);
    for (int c = 0; c < s.noise_bank.cols; ++c)
      row[c] = static_cast<int8_t>(
          std::clamp(std::lround(options.noise_sigma * s.sensor_rng.Normal()), -127L, 127L));
  }
  if (options.vignetting > 0) {
    s.vignette_gain.create(options.height, options.width, CV_16UC1);
    const double cx = 0.5 * (options.width - 1), cy = 0.5 * (options.height - 1);
    const double r2max = cx * cx + cy * cy;
    for (int r = 0; r < options.height; ++r)
      for (int c = 0; c < options.width; ++c) {
        const double r2 = ((c - cx) * (c - cx) + (r - cy) * (r - cy)) / r2max;
        s.vignette_gain.at<uint16_t>(r, c) =
            static_cast<uint16_t>(std::lround(256 * (1 - options.vignetting * r2)));
      }
  }
  for (int i = 0; i < 256; ++i) s.shadow_lut[i] = static_cast<uint8_t>(i * 0.55);
  s.image.create(options.height, options.width, CV_8UC1);
  s.labels.create(options.height, options.width, CV_32SC1);
}

Simulator::~Simulator() = default;

const SimulationOptions& Simulator::options() const { return impl_->o; }

double Simulator::mean_traffic_speed_kmh() const {
  double sum = 0;
  int n = 0;
  for (const auto& v : impl_->world->vehicles()) {
    if (v.parked) continue;
    sum += v.speed;
    ++n;
  }
  return n > 0 ? 3.6 * sum / n : 0.0;
}

SimulatedClip RenderClip(const SimulationOptions& options) {
  Simulator sim(options);
  SimulatedClip clip;
  SimulatedFrame f;
  while (sim.Next(&f)) {
    clip.frames.push_back(f.image.clone());
    clip.moving.emplace_back();
    for (const SimulatedObject& o : f.objects) {
      if (o.moving) clip.moving.back().push_back(o.gt);
    }
    clip.H_true.push_back(f.H_curr_from_prev);
    clip.fault.push_back(f.fault);
  }
  return clip;
}

int Simulator::world_vehicle_count() const {
  return static_cast<int>(impl_->world->vehicles().size());
}

void Simulator::Impl::Render(const cv::Matx33d& G, int frame_index,
                             std::vector<SimulatedObject>* objects,
                             std::vector<std::vector<cv::Point2d>>* occluders,
                             std::vector<std::vector<cv::Point2d>>* structures) {
  const int W = o.width, H = o.height;
  const double ppm = world->px_per_m();
  const cv::Matx33d image_from_texture = G * cv::Matx33d(1 / ppm, 0, 0, 0, 1 / ppm, 0, 0, 0, 1);
  cv::warpPerspective(world->texture(), image, cv::Mat(image_from_texture), image.size(),
                      cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  labels.setTo(cv::Scalar(0));

  // View bounds in the world.
  const cv::Matx33d world_from_image = G.inv();
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const cv::Point2d& q : MappedCorners(world_from_image, W, H)) {
    x0 = std::min(x0, q.x);
    y0 = std::min(y0, q.y);
    x1 = std::max(x1, q.x);
    y1 = std::max(y1, q.y);
  }
  const double pad = 15;
  const cv::Rect2d view(x0 - pad, y0 - pad, x1 - x0 + 2 * pad, y1 - y0 + 2 * pad);

  auto project = [&](const std::vector<cv::Point2d>& in, std::vector<cv::Point2d>* out) {
    out->resize(in.size());
    for (size_t i = 0; i < in.size(); ++i) (*out)[i] = Apply(G, in[i]);
  };
  // Draws a polygon into the image, turning each pixel value v into to(v):
  // with hard edges, or blended by the pixel's coverage.
  const int subrows = o.antialias_subrows;
  auto paint = [&](const std::vector<cv::Point2d>& poly, auto to) {
    if (subrows == 0) {
      simulation::RasterizeConvex(poly, W, H, [&](int r, int c0, int c1) {
        uint8_t* row = image.ptr<uint8_t>(r);
        for (int c = c0; c < c1; ++c) row[c] = to(row[c]);
      });
      return;
    }
    simulation::RasterizeConvexCoverage(
        poly, W, H, subrows, &coverage, [&](int r, int c0, int c1, const float* a) {
          uint8_t* row = image.ptr<uint8_t>(r);
          for (int c = c0; c < c1; ++c) {
            const float v = row[c] + a[c - c0] * (static_cast<float>(to(row[c])) - row[c]);
            row[c] = static_cast<uint8_t>(v + 0.5f);
          }
        });
  };
  auto fill = [&](const std::vector<cv::Point2d>& poly, uint8_t grey) {
    paint(poly, [grey](uint8_t) { return grey; });
  };
  auto shade = [&](const std::vector<cv::Point2d>& poly) {
    paint(poly, [this](uint8_t v) { return shadow_lut[v]; });
  };
  auto label = [&](const std::vector<cv::Point2d>& poly, int32_t id) {
    simulation::RasterizeConvex(poly, W, H, [&](int r, int c0, int c1) {
      std::fill(labels.ptr<int32_t>(r) + c0, labels.ptr<int32_t>(r) + c1, id);
    });
  };

  // Vehicles: parked first, then moving; later ones lie on top.
  const auto& vehicles = world->vehicles();
  drawn.clear();
  for (int pass = 0; pass < 2; ++pass)
    for (int i = 0; i < static_cast<int>(vehicles.size()); ++i)
      if (vehicles[i].parked == (pass == 0) && view.contains(vehicles[i].pos)) drawn.push_back(i);
  drawn_polygons.resize(drawn.size());
  const cv::Point2d sun = simulation::World::SunShadowPerM();
  for (size_t k = 0; k < drawn.size(); ++k) {
    const simulation::Vehicle& v = vehicles[drawn[k]];
    simulation::World::BodyOutline(v, &outline_world);
    scratch = outline_world;
    const cv::Point2d shift = sun * simulation::World::BodyHeight(v);
    for (const auto& q : outline_world) scratch.push_back(q + shift);
    project(simulation::ConvexHull(scratch), &outline_img);
    shade(outline_img);
    project(outline_world, &drawn_polygons[k]);
    fill(drawn_polygons[k], v.look.body);
    label(drawn_polygons[k], v.id);
    simulation::World::BodyDetails(v, &details);
    for (const auto& d : details) {
      project(d.polygon, &outline_img);
      fill(outline_img, d.grey);
    }
  }

  // Occluders above everything.
  for (const auto& occ : world->occluders()) {
    if ((occ.bounds & view).area() <= 0) continue;
    project(occ.outline, &outline_img);
    occluders->push_back(outline_img);
    fill(outline_img, occ.grey);
    label(outline_img, 0);
    for (const auto& d : occ.details) {
      project(d.polygon, &outline_img);
      fill(outline_img, d.grey);
    }
  }

  // Buildings lean over trees, power lines and bridges near them.
  if (scene.tall_buildings) DrawBuildings(G, view, fill, label, structures);

  // Ground truth from the label mask.
  objects->clear();
  for (size_t k = 0; k < drawn.size(); ++k) {
    const simulation::Vehicle& v = vehicles[drawn[k]];
    const auto& poly = drawn_polygons[k];
    double px0 = INFINITY, py0 = INFINITY, px1 = -INFINITY, py1 = -INFINITY;
    for (const auto& q : poly) {
      px0 = std::min(px0, q.x);
      py0 = std::min(py0, q.y);
      px1 = std::max(px1, q.x);
      py1 = std::max(py1, q.y);
    }
    const int c0 = std::max(0, static_cast<int>(std::floor(px0)));
    const int r0 = std::max(0, static_cast<int>(std::floor(py0)));
    const int c1 = std::min(W - 1, static_cast<int>(std::ceil(px1)));
    const int r1 = std::min(H - 1, static_cast<int>(std::ceil(py1)));
    int count = 0, bc0 = W, br0 = H, bc1 = -1, br1 = -1;
    for (int r = r0; r <= r1; ++r) {
      const int32_t* row = labels.ptr<int32_t>(r);
      for (int c = c0; c <= c1; ++c) {
        if (row[c] != v.id) continue;
        ++count;
        bc0 = std::min(bc0, c);
        bc1 = std::max(bc1, c);
        br0 = std::min(br0, r);
        br1 = std::max(br1, r);
      }
    }
    if (count == 0) continue;
    SimulatedObject obj;
    obj.gt.frame = frame_index;
    obj.gt.id = v.id;
    obj.gt.box = Box{static_cast<double>(bc0), static_cast<double>(br0),
                     static_cast<double>(bc1 - bc0 + 1), static_cast<double>(br1 - br0 + 1)};
    obj.gt.consider = !v.look.two_wheeler;
    obj.gt.object_class = v.look.object_class;
    obj.body_pixels = static_cast<int>(simulation::ConvexPixelCount(poly));
    obj.visible_pixels = count;
    obj.gt.visibility = obj.body_pixels > 0 ? std::min(1.0, double(count) / obj.body_pixels) : 0;
    obj.speed_kmh = v.speed * 3.6;
    obj.moving = obj.speed_kmh > o.moving_speed_kmh;
    obj.velocity_px = Apply(G, v.pos) - Apply(G, v.pos - v.heading * (v.speed * dt));
    const cv::Point2d axis = Apply(G, v.pos + v.heading * 0.5) - Apply(G, v.pos - v.heading * 0.5);
    obj.heading_rad = std::atan2(axis.y, axis.x);
    obj.body_polygon = poly;
    objects->push_back(std::move(obj));
  }
}

void Simulator::Impl::Sensor(bool strong_blur) {
  if (o.blur_sigma_px > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), o.blur_sigma_px);
  if (strong_blur) cv::GaussianBlur(image, image, cv::Size(0, 0), o.fault_blur_sigma_px);
  if (o.noise_sigma > 0) {
    const int ox = sensor_rng.Int(noise_bank.cols - o.width + 1);
    const int oy = sensor_rng.Int(noise_bank.rows - o.height + 1);
    for (int r = 0; r < o.height; ++r) {
      uint8_t* row = image.ptr<uint8_t>(r);
      const int8_t* n = noise_bank.ptr<int8_t>(r + oy) + ox;
      for (int c = 0; c < o.width; ++c) {
        const int v = row[c] + n[c];
        row[c] = static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
      }
    }
  }
  if (!vignette_gain.empty()) {
    for (int r = 0; r < o.height; ++r) {
      uint8_t* row = image.ptr<uint8_t>(r);
      const uint16_t* g = vignette_gain.ptr<uint16_t>(r);
      for (int c = 0; c < o.width; ++c) row[c] = static_cast<uint8_t>((row[c] * g[c]) >> 8);
    }
  }
  if (o.jpeg_quality > 0) {
    cv::imencode(".jpg", image, jpeg_buffer, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality});
    cv::imdecode(jpeg_buffer, cv::IMREAD_GRAYSCALE, &image);
  }
}

bool Simulator::Next(SimulatedFrame* frame) {
  Impl& s = *impl_;
  if (s.delivered >= s.o.frames) return false;
  const int index = s.delivered;
  const bool in_fault = s.InFault(index);
  frame->index = index;
  frame->fault = in_fault;
  frame->occluders.clear();
  frame->structures.clear();

  // Advance the world to this frame's time (frame 0 is the initial state).
  int steps = index == 0 ? 0 : 1;
  if (s.fault == SimulationFault::kDropped && index == s.o.fault_start && index > 0)
    steps += s.o.fault_frames;
  for (int i = 0; i < steps; ++i) {
    ++s.step;
    if (s.fault == SimulationFault::kFastRotation && in_fault)
      s.fault_yaw += s.o.fault_rotation_deg_per_frame * kPi / 180;
    s.world->Step(s.dt, s.step * s.dt);
  }
  if (s.fault == SimulationFault::kCut && index == s.o.fault_start) s.cut_phase += kPi;
  const cv::Matx33d G = s.Camera(s.step * s.dt, index);

  const bool frozen = s.fault == SimulationFault::kFrozen && in_fault && index > 0;
  const bool blank =
      in_fault && (s.fault == SimulationFault::kBlack || s.fault == SimulationFault::kUniform);
  if (frozen) {
    frame->H_curr_from_prev = cv::Matx33d::eye();
    s.last_image.copyTo(frame->image);
    frame->objects = s.last_objects;
    frame->occluders = s.last_occluders;
    frame->structures = s.last_structures;
    for (auto& obj : frame->objects) obj.gt.frame = index;
    if (s.o.render_labels) s.last_labels.copyTo(frame->labels);
    frame->image_from_world = s.G_prev;
    ++s.delivered;
    return true;
  }
  if (!s.have_prev) {
    frame->H_curr_from_prev = cv::Matx33d::eye();
  } else if (s.fault == SimulationFault::kCut && index == s.o.fault_start) {
    frame->H_curr_from_prev = cv::Matx33d::zeros();
  } else {
    frame->H_curr_from_prev = Normalized(G * s.G_prev.inv());
  }
  s.G_prev = G;
  s.have_prev = true;
  frame->image_from_world = G;

  if (blank) {
    frame->image.create(s.o.height, s.o.width, CV_8UC1);
    frame->image.setTo(cv::Scalar(s.fault == SimulationFault::kBlack ? 0 : 128));
    frame->objects.clear();
    if (s.o.render_labels) {
      frame->labels.create(s.o.height, s.o.width, CV_32SC1);
      frame->labels.setTo(cv::Scalar(0));
    }
  } else {
    s.Render(G, index, &frame->objects, &frame->occluders, &frame->structures);
    s.Sensor(s.fault == SimulationFault::kBlur && in_fault);
    s.image.copyTo(frame->image);
    if (s.o.render_labels) s.labels.copyTo(frame->labels);
    if (s.fault == SimulationFault::kFrozen) {
      s.image.copyTo(s.last_image);
      s.last_objects = frame->objects;
      s.last_occluders = frame->occluders;
      s.last_structures = frame->structures;
      if (s.o.render_labels) s.labels.copyTo(s.last_labels);
    }
  }
  ++s.delivered;
  return true;
}

}  // namespace aerostack
