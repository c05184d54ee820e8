// The scene presets of SimulationOptions::preset (simulator.h) and the
// option overrides on top of them.
#include "aerostack/simulation/world.h"

namespace aerostack::simulation {

SceneParams ResolveScene(const SimulationOptions& options) {
  SceneParams p;
  switch (options.ParsedPreset()) {
    case SimulationPreset::kUrban:
      break;
    case SimulationPreset::kOcclusion:
      p.trees_per_100m = 5;
      p.tree_radius_min_m = 3.5;
      p.tree_radius_max_m = 6.5;
      p.tree_offset_m = 6.0;
      p.bridges = 4;
      p.power_lines = 4;
      break;
    case SimulationPreset::kParked:
      p.parked_per_100m = 11;
      p.parked_touching_fraction = 0.6;
      p.trees_per_100m = 0.5;
      break;
    case SimulationPreset::kTexture:
      p.cobblestone_roads = true;
      p.ground_noise = 10;
      p.trees_per_100m = 0.5;
      break;
    case SimulationPreset::kOvertake:
      p.overtaking_pairs = true;
      p.turn_probability = 0;
      p.two_wheeler_fraction = 0;
      p.traffic_per_km = 3.5;
      break;
    case SimulationPreset::kTurning:
      p.turn_probability = 0.8;
      break;
    case SimulationPreset::kDense:
      p.traffic_per_km = 10.5;
      p.parked_per_100m = 2;
      break;
    case SimulationPreset::kCalm:
      p.traffic_per_km = 1.0;
      p.two_wheeler_fraction = 0;
      p.parked_per_100m = 0;
      p.trees_per_100m = 0;
      p.power_lines = 0;
      p.bridges = 0;
      p.markings = false;
      p.textured_blocks = false;
      p.ground_noise = 3;
      p.turn_probability = 0.1;
      break;
    case SimulationPreset::kOblique:
      p.building_height_scale = 2;
      p.tall_buildings = true;
      p.camera_tilt_deg = 35;
      break;
  }
  if (options.traffic_per_km >= 0) p.traffic_per_km = options.traffic_per_km;
  if (options.turn_probability >= 0) p.turn_probability = options.turn_probability;
  if (options.two_wheeler_fraction >= 0) p.two_wheeler_fraction = options.two_wheeler_fraction;
  if (options.parked_per_100m >= 0) p.parked_per_100m = options.parked_per_100m;
  if (options.trees_per_100m >= 0) p.trees_per_100m = options.trees_per_100m;
  p.overtake_relative_kmh = options.overtake_relative_kmh;
  if (options.tilt_deg >= 0) p.camera_tilt_deg = options.tilt_deg;
  return p;
}

}  // namespace aerostack::simulation
