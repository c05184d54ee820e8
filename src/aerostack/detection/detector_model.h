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

// Environment variable naming the folder that holds the shipped model; it
// takes precedence over the search below.
inline constexpr const char* kDataDirEnv = "AEROSTACK_DATA_DIR";
// How many folders above the binary the search goes: enough for
// PREFIX/lib/python3/dist-packages/aerostack/ and the build tree's tests.
inline constexpr int kDataDirSearchDepth = 4;

// The model shipped with aerostack (trained on the real drone images; see
// models/README.md): $AEROSTACK_DATA_DIR/vehicle_detector.model if the
// variable is set, else share/aerostack/vehicle_detector.model in the
// folder of the binary that holds this code (the executable, or the Python
// extension) or one of the kDataDirSearchDepth folders above it, else in
// the data folder of the prefix the build was configured to install into
// (for programs built against the installed package). An installed tree has
// it at PREFIX/share/aerostack; the build tree gets a copy at
// build/share/aerostack at configure time. Throws aerostack::Error naming
// where it looked when the model is not found.
std::string DefaultDetectorModelPath();

}  // namespace aerostack
