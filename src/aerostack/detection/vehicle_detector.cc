#include "aerostack/detection/vehicle_detector.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"
#include "aerostack/util/options.h"

namespace aerostack {

void DetectorOptions::DescribeFields(OptionSet* set) {
  set->Add("model_path", &model_path,
           "detector model file; empty = the model shipped in <repo>/models");
  set->Add("score_threshold", &score_threshold,
           "score threshold on the boosted sum H (used when use_model_threshold = false)",
           Range{-100.0, 100.0});
  set->Add("use_model_threshold", &use_model_threshold,
           "use the threshold stored in the model file instead of score_threshold");
  set->Add("stride_cells", &stride_cells, "sliding-window step, cells (1 cell = shrink px)",
           Range{1, 16});
  set->Add("scales", &scales,
           "image rescale factors after GSD normalisation, comma-separated (each in [0.1, 4])");
  set->Add("nms_iou", &nms_iou, "NMS: suppress boxes with IoU above this with a better box",
           Range{0.0, 1.0});
  set->Add("model_gsd_m_per_px", &model_gsd_m_per_px, "GSD the model was trained at, m/px",
           Range{0.001, 100.0});
  // gsd_m_per_px is not a config key of its own: the pipeline sets it from
  // pipeline.gsd_m_per_px so the GSD is given once.
  set->Add("min_valid_fraction", &min_valid_fraction,
           "skip windows with less than this fraction of in-frame pixels", Range{0.0, 1.0});
  set->Add("use_cascade", &use_cascade, "constant soft cascade (early exit) while scoring");
  set->Add("cascade_threshold", &cascade_threshold,
           "soft cascade: stop scoring a window once its running sum is <= this",
           Range{-100.0, 100.0});
}

std::vector<double> DetectorOptions::ParsedScales() const {
  std::vector<double> out;
  std::stringstream in(scales);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    while (end != nullptr && *end == ' ') ++end;
    if (item.find_first_not_of(' ') == std::string::npos || end == nullptr || *end != '\0' ||
        !std::isfinite(v) || v < 0.1 || v > 4.0) {
      throw Error(fmt::format("detector.scales = \"{}\": \"{}\" is not a factor in [0.1, 4]",
                              scales, item));
    }
    out.push_back(v);
  }
  if (out.empty() || out.size() > 16) {
    throw Error(
        fmt::format("detector.scales = \"{}\": give 1 to 16 comma-separated factors", scales));
  }
  return out;
}

void DetectorOptions::Check() const {
  CheckFields(*this);
  CheckOption(gsd_m_per_px > 0 && gsd_m_per_px < 100, "pipeline", "gsd_m_per_px", gsd_m_per_px,
              "must be in (0, 100)");
  // The cascade drops a window once its running sum reaches
  // cascade_threshold, so a higher value than the score threshold would
  // silently drop windows that score above it.
  CheckOption(!use_cascade || use_model_threshold || cascade_threshold < score_threshold,
              kSection, "cascade_threshold", cascade_threshold,
              "must be below detector.score_threshold (or set detector.use_cascade = false)");
  ParsedScales();
}

VehicleDetector::VehicleDetector(const DetectorOptions& options)
    : VehicleDetector(options,
                      LoadDetectorModel(options.model_path.empty() ? DefaultDetectorModelPath()
                                                                   : options.model_path)) {}

VehicleDetector::VehicleDetector(const DetectorOptions& options, DetectorModel model)
    : options_(options), model_(std::move(model)) {
  options_.Check();
  scales_ = options_.ParsedScales();
  threshold_ = options_.use_model_threshold ? model_.threshold : options_.score_threshold;
  if (std::fabs(model_.gsd_m_per_px - options_.model_gsd_m_per_px) >
      0.01 * options_.model_gsd_m_per_px) {
    LogWarning("detector.model_gsd_m_per_px = {} differs from the GSD the model file states ({})",
               options_.model_gsd_m_per_px, model_.gsd_m_per_px);
  }
}

namespace {

struct ScanScratch {
  cv::Mat resized, valid_resized, valid_integral;
  ChannelScratch channel_scratch;
  ChannelImage channels;
  std::vector<int32_t> offsets;
  int offsets_cells_w = -1, offsets_cells_h = -1;
};

ScanScratch& ThreadScratch() {
  thread_local ScanScratch scratch;
  return scratch;
}

}  // namespace

void VehicleDetector::ScanScale(const cv::Mat& image, const cv::Mat& valid, double factor,
                                double threshold, std::vector<ScoredBox>* boxes) const {
  AEROSTACK_CHECK(image.type() == CV_8UC1 && factor > 0);
  const int ww = model_.window_width, wh = model_.window_height;
  const int shrink = model_.channels.shrink;
  const int rw = static_cast<int>(std::lround(image.cols * factor));
  const int rh = static_cast<int>(std::lround(image.rows * factor));
  if (rw < ww || rh < wh) return;
  ScanScratch& s = ThreadScratch();
  const int interpolation = factor < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR;
  if (rw == image.cols && rh == image.rows) {
    image.copyTo(s.resized);
  } else {
    cv::resize(image, s.resized, cv::Size(rw, rh), 0, 0, interpolation);
  }
  const bool use_valid = !valid.empty();
  if (use_valid) {
    AEROSTACK_CHECK(valid.type() == CV_8UC1 && valid.size() == image.size());
    cv::resize(valid, s.valid_resized, cv::Size(rw, rh), 0, 0, cv::INTER_NEAREST);
    cv::integral(s.valid_resized, s.valid_integral, CV_32S);
  }
  ComputeChannels(model_.channels, s.resized, &s.channel_scratch, &s.channels);
  const ChannelImage& ch = s.channels;
  if (s.offsets_cells_w != ch.cells_w || s.offsets_cells_h != ch.cells_h) {
    s.offsets = WindowFeatureOffsets(model_.channels, ww, wh, ch.cells_w, ch.cells_h);
    s.offsets_cells_w = ch.cells_w;
    s.offsets_cells_h = ch.cells_h;
  }
  const int wcw = ww / shrink, wch = wh / shrink;
  const int stride = options_.stride_cells;
  const double min_valid = options_.min_valid_fraction * 255.0 * ww * wh;
  const Box& ob = model_.object_box;
  for (int cy = 0; cy + wch <= ch.cells_h; cy += stride) {
    for (int cx = 0; cx + wcw <= ch.cells_w; cx += stride) {
      const int x0 = cx * shrink, y0 = cy * shrink;
      if (use_valid) {
        const cv::Mat& I = s.valid_integral;
        const double sum = static_cast<double>(I.at<int>(y0 + wh, x0 + ww)) -
                           I.at<int>(y0, x0 + ww) - I.at<int>(y0 + wh, x0) + I.at<int>(y0, x0);
        if (sum < min_valid) continue;
      }
      const float* base = ch.data.data() + cy * ch.cells_w + cx;
      double score = 0.0;
      if (options_.use_cascade) {
        if (!model_.trees.ScoreCascade(base, s.offsets.data(), options_.cascade_threshold,
                                       &score)) {
          continue;
        }
      } else {
        score = model_.trees.Score(base, s.offsets.data());
      }
      if (score <= threshold) continue;
      // Resized pixel (u, v) covers image pixel (u / factor, v / factor).
      const double fx = static_cast<double>(rw) / image.cols;
      const double fy = static_cast<double>(rh) / image.rows;
      boxes->push_back({Box{(x0 + ob.x) / fx, (y0 + ob.y) / fy, ob.w / fx, ob.h / fy}, score});
    }
  }
}

void VehicleDetector::Detect(const SearchPatch& patch, std::vector<ScoredBox>* boxes) const {
  if (patch.image.empty()) return;
  AEROSTACK_CHECK(patch.image.type() == CV_8UC1);
  const double gsd_factor = options_.gsd_m_per_px / options_.model_gsd_m_per_px;
  // A patch smaller than the window at some scale is padded with 127 (marked
  // invalid), so vehicles filling a tight ROI are still scanned.
  const double min_factor = gsd_factor * *std::min_element(scales_.begin(), scales_.end());
  const int need_w = static_cast<int>(std::ceil(model_.window_width / min_factor)) + 1;
  const int need_h = static_cast<int>(std::ceil(model_.window_height / min_factor)) + 1;
  const cv::Mat* image = &patch.image;
  const cv::Mat* valid = &patch.valid;
  int pad_x = 0, pad_y = 0;
  thread_local cv::Mat padded, padded_valid;
  if (patch.image.cols < need_w || patch.image.rows < need_h) {
    pad_x = std::max(0, need_w - patch.image.cols + 1) / 2;
    pad_y = std::max(0, need_h - patch.image.rows + 1) / 2;
    cv::copyMakeBorder(patch.image, padded, pad_y, pad_y, pad_x, pad_x, cv::BORDER_CONSTANT,
                       cv::Scalar(127));
    const cv::Mat inside =
        patch.valid.empty() ? cv::Mat(patch.image.size(), CV_8UC1, cv::Scalar(255)) : patch.valid;
    cv::copyMakeBorder(inside, padded_valid, pad_y, pad_y, pad_x, pad_x, cv::BORDER_CONSTANT,
                       cv::Scalar(0));
    image = &padded;
    valid = &padded_valid;
  }
  thread_local std::vector<ScoredBox> candidates;
  candidates.clear();
  for (double s : scales_) ScanScale(*image, *valid, gsd_factor * s, threshold_, &candidates);
  NonMaximumSuppression(options_.nms_iou, &candidates);
  for (ScoredBox& c : candidates) {
    c.box.x -= pad_x;
    c.box.y -= pad_y;
    boxes->push_back(c);
  }
}

void NonMaximumSuppression(double max_iou, std::vector<ScoredBox>* boxes) {
  std::stable_sort(boxes->begin(), boxes->end(), [](const ScoredBox& a, const ScoredBox& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.box.y != b.box.y) return a.box.y < b.box.y;
    return a.box.x < b.box.x;
  });
  size_t kept = 0;
  for (size_t i = 0; i < boxes->size(); ++i) {
    bool keep = true;
    for (size_t k = 0; k < kept && keep; ++k) {
      keep = IoU((*boxes)[i].box, (*boxes)[k].box) <= max_iou;
    }
    if (keep) (*boxes)[kept++] = (*boxes)[i];
  }
  boxes->resize(kept);
}

}  // namespace aerostack
