// The vehicle detector's model file (METHOD.md item 5): the channel
// configuration, the window geometry, the boosted trees and the metadata the
// detector needs to use them. Versioned text, written with fixed formatting
// (floats with 9 significant digits, which round-trip exactly), so the same
// model always gives the same bytes:
//
//   aerostack-detector-model
//   version 1
//   window 16 32                      window width x height, px (upright: length is vertical)
//   gsd_m_per_px 0.3                  GSD of the training samples
//   object_box 4.5 8.5 7 15           vehicle body inside the window, px
//   threshold 0                       score threshold chosen in training
//   channels <key value>...           ChannelOptions
//   feature_dim 1024                  must equal the features of the window
//   trees 256 depth 2
//   <f_0> <thr_0> ... <f_{n-1}> <thr_{n-1}> <leaf_0> ... <leaf_{2^d-1}>   one line per tree
//   end
//
// Loading validates everything (magic, version, numbers, feature dimension,
// feature indices, tree count, trailing "end") and throws aerostack::Error
// with one line naming the file and the problem.
#pragma once

#include <string>
#include <string_view>

#include "aerostack/detection/adaboost.h"
#include "aerostack/detection/channel_features.h"
#include "aerostack/geometry/box.h"

namespace aerostack {

inline constexpr const char* kDetectorModelMagic = "aerostack-detector-model";
inline constexpr int kDetectorModelVersion = 1;

struct DetectorModel {
  ChannelOptions channels;
  int window_width = 16;   // px, across the vehicle
  int window_height = 32;  // px, along the vehicle (motion direction up)
  double gsd_m_per_px = 0.3;
  Box object_box;          // the vehicle body inside the window, window px
  double threshold = 0.0;  // recommended score threshold (H > threshold: vehicle)
  BoostedTrees trees;

  int feature_dim() const { return WindowFeatureCount(channels, window_width, window_height); }
};

std::string FormatDetectorModel(const DetectorModel& model);
// `name` is used in error messages (the file path).
DetectorModel ParseDetectorModel(std::string_view text, const std::string& name);

void SaveDetectorModel(const DetectorModel& model, const std::string& path);  // atomic
DetectorModel LoadDetectorModel(const std::string& path);

// <source dir>/models/vehicle_detector.model: the model shipped with the
// repository (trained on the real drone images; see models/README.md).
std::string DefaultDetectorModelPath();

}  // namespace aerostack
