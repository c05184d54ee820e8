#include "aerostack/detection/training_augmentation.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"
#include "aerostack/util/random.h"

namespace aerostack {

void AppearanceAugmentationOptions::DescribeFields(OptionSet* set) {
  set->Add("augment_copies", &copies,
           "degraded copies of each training image (blur, shadow, gamma, noise, JPEG at a random "
           "source GSD); 0 = off",
           Range{0, 16});
  set->Add("augment_min_gsd_m_per_px", &min_gsd_m_per_px,
           "finest GSD of the simulated footage, m/px", Range{0.01, 10.0});
  set->Add("augment_max_gsd_m_per_px", &max_gsd_m_per_px,
           "coarsest GSD of the simulated footage, m/px", Range{0.01, 10.0});
  set->Add("augment_max_blur_px", &max_blur_px, "largest Gaussian blur sigma, source px",
           Range{0.0, 10.0});
  set->Add("augment_motion_blur_probability", &motion_blur_probability,
           "probability of a linear motion-blur kernel", Range{0.0, 1.0});
  set->Add("augment_max_motion_blur_px", &max_motion_blur_px,
           "longest motion-blur kernel, source px", Range{2.0, 32.0});
  set->Add("augment_shadow_probability", &shadow_probability,
           "probability of a hard cast shadow across the image", Range{0.0, 1.0});
  set->Add("augment_min_shadow_factor", &min_shadow_factor,
           "darkest shadow, fraction of the lit grey level", Range{0.05, 0.85});
  set->Add("augment_max_gamma", &max_gamma, "gamma drawn log-uniformly in [1/g, g]",
           Range{1.0, 4.0});
  set->Add("augment_min_contrast", &min_contrast, "lowest contrast factor", Range{0.05, 4.0});
  set->Add("augment_max_contrast", &max_contrast, "highest contrast factor", Range{0.05, 4.0});
  set->Add("augment_max_brightness", &max_brightness, "largest brightness offset, grey levels",
           Range{0.0, 128.0});
  set->Add("augment_max_noise", &max_noise, "largest sensor-noise sigma, grey levels",
           Range{0.0, 64.0});
  set->Add("augment_min_jpeg_quality", &min_jpeg_quality, "lowest JPEG quality", Range{1, 100});
  set->Add("augment_max_jpeg_quality", &max_jpeg_quality, "highest JPEG quality", Range{1, 100});
}

void AppearanceAugmentationOptions::Check() const {
  CheckOption(min_gsd_m_per_px <= max_gsd_m_per_px, "train_detector", "augment_min_gsd_m_per_px",
              min_gsd_m_per_px, "must not exceed augment_max_gsd_m_per_px");
  CheckOption(min_contrast <= max_contrast, "train_detector", "augment_min_contrast", min_contrast,
              "must not exceed augment_max_contrast");
  CheckOption(min_jpeg_quality <= max_jpeg_quality, "train_detector", "augment_min_jpeg_quality",
              min_jpeg_quality, "must not exceed augment_max_jpeg_quality");
}

namespace {

double LogUniform(Rng* rng, double lo, double hi) {
  return std::exp(rng->Uniform(std::log(lo), std::log(hi)));
}

// A normalised line kernel of `length` px along `angle_rad`.
cv::Mat MotionKernel(double length, double angle_rad) {
  const int size = 2 * static_cast<int>(std::ceil(0.5 * length)) + 1;
  cv::Mat k = cv::Mat::zeros(size, size, CV_32F);
  const double c = 0.5 * (size - 1), dx = std::cos(angle_rad), dy = std::sin(angle_rad);
  const int steps = 4 * size;
  for (int i = 0; i <= steps; ++i) {
    const double t = length * (static_cast<double>(i) / steps - 0.5);
    const int x = static_cast<int>(std::lround(c + t * dx));
    const int y = static_cast<int>(std::lround(c + t * dy));
    if (x >= 0 && y >= 0 && x < size && y < size) k.at<float>(y, x) += 1.0f;
  }
  return k / cv::sum(k)[0];
}

}  // namespace

void DegradeTrainingImage(const AppearanceAugmentationOptions& o, double model_gsd_m_per_px,
                          const cv::Mat& grey, uint64_t seed, cv::Mat* degraded) {
  if (grey.empty() || grey.type() != CV_8UC1) {
    throw Error("DegradeTrainingImage: expected a non-empty 8-bit grey image");
  }
  Rng draws(seed * 0x9E3779B97F4A7C15ull + 0x5851F42D4C957F2Dull);
  // Every draw is made whether or not it is used, so one option's value
  // does not shift the others' draws.
  const double gsd = LogUniform(&draws, o.min_gsd_m_per_px, o.max_gsd_m_per_px);
  const double blur_sigma = draws.Uniform(0, o.max_blur_px);
  const bool motion = draws.Chance(o.motion_blur_probability);
  const double motion_length = draws.Uniform(2, std::max(2.0, o.max_motion_blur_px));
  const double motion_angle = draws.Uniform(0, M_PI);
  const bool shadow = draws.Chance(o.shadow_probability);
  const double shadow_factor = draws.Uniform(o.min_shadow_factor, 0.85);
  const double shadow_angle = draws.Uniform(0, 2 * M_PI);
  const double shadow_offset = draws.Uniform(-0.4, 0.4);
  const double gamma = LogUniform(&draws, 1.0 / o.max_gamma, o.max_gamma);
  const double contrast = draws.Uniform(o.min_contrast, o.max_contrast);
  const double brightness = draws.Uniform(-o.max_brightness, o.max_brightness);
  const double noise_sigma = draws.Uniform(0, o.max_noise);
  const int quality =
      static_cast<int>(std::lround(draws.Uniform(o.min_jpeg_quality, o.max_jpeg_quality)));
  const uint64_t noise_seed = draws.Bits();

  // 1. The footage's pixel grid.
  const double factor = model_gsd_m_per_px / gsd;  // source px per model px
  const cv::Size source_size(std::max(8, static_cast<int>(std::lround(grey.cols * factor))),
                             std::max(8, static_cast<int>(std::lround(grey.rows * factor))));
  cv::Mat img;
  // Finer footage than the model: nearest-neighbour, so that resampling back
  // returns the detail the image has (interpolation would blur it).
  cv::resize(grey, img, source_size, 0, 0, factor < 1 ? cv::INTER_AREA : cv::INTER_NEAREST);
  img.convertTo(img, CV_32F);

  // 2. Optics and motion.
  if (blur_sigma > 0.05) cv::GaussianBlur(img, img, cv::Size(0, 0), blur_sigma);
  if (motion) cv::filter2D(img, img, -1, MotionKernel(motion_length, motion_angle));

  // 3. A cast shadow: one side of a line through a point near the centre.
  if (shadow) {
    const double nx = std::cos(shadow_angle), ny = std::sin(shadow_angle);
    const double cx = img.cols * (0.5 + shadow_offset), cy = img.rows * (0.5 + shadow_offset);
    for (int y = 0; y < img.rows; ++y) {
      float* row = img.ptr<float>(y);
      for (int x = 0; x < img.cols; ++x) {
        if ((x - cx) * nx + (y - cy) * ny > 0) row[x] *= static_cast<float>(shadow_factor);
      }
    }
  }

  // 4. Gamma, contrast, brightness.
  const double mean = cv::mean(img)[0];
  img.forEach<float>([&](float& v, const int*) {
    const double g = 255.0 * std::pow(std::clamp(v, 0.0f, 255.0f) / 255.0, gamma);
    v = static_cast<float>(mean + contrast * (g - mean) + brightness);
  });

  // 5. Sensor noise.
  if (noise_sigma > 0.05) {
    cv::Mat noise(img.size(), CV_32F);
    cv::RNG rng(noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
    img += noise;
  }
  cv::Mat source8;
  img.convertTo(source8, CV_8U);  // saturates

  // 6. Compression.
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", source8, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
  const cv::Mat decoded = cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);

  cv::resize(decoded, *degraded, grey.size(), 0, 0, factor > 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
}

}  // namespace aerostack
