// Appearance augmentation of detector training images: each copy of a
// training image (already at the model's GSD) is degraded as a different
// camera would have seen it, so that the detector scores vehicles in real
// footage as it scores them in the clean drone images it is trained on.
//
// One copy, all draws from one seeded stream:
//  1. Source GSD g, log-uniform in [min_gsd, max_gsd] m/px: the image is
//     resampled by model_gsd / g to the footage's own pixel grid (INTER_AREA
//     to a coarser grid; nearest-neighbour to a finer one, which keeps the
//     image's detail), degraded there, and resampled back (INTER_LINEAR from
//     a coarser grid, INTER_AREA from a finer one), so that blur, noise and
//     compression blocks have the size they have in footage of that GSD after
//     the pipeline's resampling.
//  2. Optics and motion: Gaussian blur, sigma uniform in [0, max_blur_px]
//     source px, then with probability motion_blur_probability a line
//     kernel of 2..max_motion_blur_px px in a random direction.
//  3. A hard cast shadow with probability shadow_probability: one side of a
//     random straight line darkened by a factor uniform in
//     [min_shadow_factor, 0.85] (building and tree shadows across roads).
//  4. Contrast and gamma: v' = 255 (v / 255)^gamma, gamma log-uniform in
//     [1 / max_gamma, max_gamma], then v'' = mean + c (v' - mean) + b with c
//     uniform in [min_contrast, max_contrast], b uniform in +-max_brightness
//     (mean: the image's mean grey before the gamma).
//  5. Sensor noise: Gaussian, sigma uniform in [0, max_noise] grey levels.
//  6. Compression: JPEG at a quality uniform in [min_jpeg_quality,
//     max_jpeg_quality] (8x8 DCT blocks, as H.264's intra blocks at the
//     bitrates of recorded flights).
// Labels do not change: the copy has the size of the input.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

namespace aerostack {

class OptionSet;

struct AppearanceAugmentationOptions {
  // Degraded copies per training image; 0 = off. Held-out images are never
  // augmented.
  int copies = 1;
  // The ranges below are moderate on purpose: wider ones (GSD to 0.5 m/px,
  // blur sigma 1.2, JPEG quality 20-80, contrast from 0.5, noise 5) raised
  // recall on real footage as much but made the model fire on the clutter
  // of sharp, clean frames (simulated urban f -0.017; docs/measurements.md,
  // "Detector model").
  // Range of the simulated footage's GSD, m/px (a low UAV to a high one).
  double min_gsd_m_per_px = 0.1;
  double max_gsd_m_per_px = 0.4;
  double max_blur_px = 0.8;              // Gaussian sigma, source px
  double motion_blur_probability = 0.3;  // of a linear motion-blur kernel
  double max_motion_blur_px = 4.0;       // its longest length, source px
  double shadow_probability = 0.3;
  double min_shadow_factor = 0.45;  // darkest shadow, fraction of the lit grey
  double max_gamma = 1.6;
  double min_contrast = 0.7;  // hazy, low-contrast footage
  double max_contrast = 1.1;
  double max_brightness = 20.0;  // grey levels
  double max_noise = 3.0;        // grey levels
  // JPEG quality range (8x8 DCT blocks like H.264's at the bitrates of
  // recorded flights).
  int min_jpeg_quality = 40;
  int max_jpeg_quality = 90;

  void DescribeFields(OptionSet* set);  // in section train_detector, prefix augment_
  void Check() const;
};

// One degraded copy of `grey` (CV_8UC1, at model_gsd_m_per_px); `seed`
// selects the draws, so the same call gives the same bytes.
void DegradeTrainingImage(const AppearanceAugmentationOptions& options, double model_gsd_m_per_px,
                          const cv::Mat& grey, uint64_t seed, cv::Mat* degraded);

}  // namespace aerostack
