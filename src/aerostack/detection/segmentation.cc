#include "aerostack/detection/segmentation.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {

std::string_view ToString(ClosingShape shape) {
  switch (shape) {
    case ClosingShape::kCross:
      return "cross";
    case ClosingShape::kRect:
      return "rect";
    case ClosingShape::kEllipse:
      return "ellipse";
  }
  return "cross";
}

bool FromString(std::string_view text, ClosingShape* shape) {
  return EnumFromString(text, {ClosingShape::kCross, ClosingShape::kRect, ClosingShape::kEllipse},
                        shape);
}

void SegmentationOptions::DescribeFields(OptionSet* set) {
  gradient.DescribeFields(set);
  set->Add("foreground_quantile", &foreground_quantile,
           "fraction q of a patch's valid pixels taken as foreground (top q of magnitudes)",
           Range{0.001, 0.999});
  set->Add("quantile_reference_gsd_m", &quantile_reference_gsd_m,
           "GSD at which foreground_quantile holds; at a finer GSD q shrinks in proportion, m/px "
           "(0 = q fixed)",
           Range{0.0, 10.0});
  set->AddEnum("closing_shape", &closing_shape, "structuring element of the closing",
               {ClosingShape::kCross, ClosingShape::kRect, ClosingShape::kEllipse});
  set->Add("closing_length_px", &closing_length_px,
           "length of the closing element along the motion direction in px (odd; 0 = "
           "closing_size_px)",
           Range{0, 31});
  set->Add("closing_size_px", &closing_size_px,
           "size of the closing element in px (odd; 1 = no closing)", Range{1, 31});
  // gsd_m_per_px is not a config key of its own: the pipeline sets it from
  // pipeline.gsd_m_per_px so the GSD is given once.
  set->Add("min_area_m2", &min_area_m2, "minimum blob area, m^2", Range{0.0, 1e4});
  set->Add("min_short_side_m", &min_short_side_m, "minimum short side of a blob box, m",
           Range{0.0, 1e3});
  set->Add("min_long_side_m", &min_long_side_m, "minimum long side of a blob box, m",
           Range{0.0, 1e3});
  set->Add("max_stack_aspect_ratio", &max_stack_aspect_ratio,
           "maximum long / short side of a blob box in a stacked patch (0 = no limit)",
           Range{0.0, 1000.0});
  set->Add("max_long_side_m", &max_long_side_m, "maximum long side of a blob box, m",
           Range{0.0, 1e4});
  set->Add("split_closing_px", &split_closing_px,
           "closing of an oversized blob's own foreground that may split it into vehicles, px "
           "(odd; 0 = no splitting)",
           Range{0, 31});
  set->Add("split_length_m", &split_length_m,
           "a blob longer than this along the motion is tried for splitting, m", Range{0.0, 1e3});
  set->Add("split_width_m", &split_width_m,
           "a blob wider than this across the motion is tried for splitting, m", Range{0.0, 1e3});
  set->Add("part_min_length_m", &part_min_length_m,
           "minimum length along the motion of each part of a split blob, m", Range{0.0, 1e3});
  set->Add("part_min_width_m", &part_min_width_m,
           "minimum width across the motion of each part of a split blob, m", Range{0.0, 1e3});
  set->Add("box_inset_px", &box_inset_px,
           "blob boxes are shrunk by this much on each side (edge responses straddle the edge), px",
           Range{0.0, 10.0});
}

void SegmentationOptions::Check() const {
  CheckFields(*this);
  CheckOption(gsd_m_per_px > 0 && gsd_m_per_px < 100, "pipeline", "gsd_m_per_px", gsd_m_per_px,
              "must be in (0, 100)");
  CheckOption(closing_size_px % 2 == 1, kSection, "closing_size_px", closing_size_px,
              "must be odd");
  CheckOption(closing_length_px == 0 || closing_length_px % 2 == 1, kSection, "closing_length_px",
              closing_length_px, "must be odd or 0");
  CheckOption(split_closing_px == 0 || split_closing_px % 2 == 1, kSection, "split_closing_px",
              split_closing_px, "must be odd or 0");
  CheckOption(min_long_side_m >= min_short_side_m, kSection, "min_long_side_m", min_long_side_m,
              "must be >= segmentation.min_short_side_m");
  CheckOption(max_long_side_m >= min_long_side_m, kSection, "max_long_side_m", max_long_side_m,
              "must be >= segmentation.min_long_side_m");
}

namespace {

// Smallest foreground fraction after scaling with the GSD, the same as
// foreground_quantile's.
constexpr double kMinQuantile = 0.001;

// Per-thread buffers, so Detect stays const and allocation-free once warm.
struct Workspace {
  cv::Mat magnitude;
  cv::Mat mask;  // pixels that take part (empty = all)
  cv::Mat foreground;
  cv::Mat closed;
  cv::Mat labels, stats, centroids;
  // Blob splitting: the blob's own foreground, closed, its components, and
  // the closing's element (rebuilt only when split_closing_px changes).
  cv::Mat part, part_closed, part_labels, part_stats, part_centroids, split_element;
  std::vector<float> values;
  std::vector<double> label_sum, part_sum;
};

Workspace& ThreadWorkspace() {
  thread_local Workspace ws;
  return ws;
}

// Magnitude, mask and thresholded foreground of `patch` into `ws`.
void Threshold(const SegmentationOptions& o, const SearchPatch& patch, Workspace* ws) {
  AEROSTACK_CHECK(patch.image.type() == CV_8UC1 && !patch.image.empty());
  AEROSTACK_CHECK(patch.valid.empty() ||
                  (patch.valid.type() == CV_8UC1 && patch.valid.size() == patch.image.size()));
  ComputeGradientMagnitude(o.gradient, patch.image, &ws->magnitude);
  const bool use_mask = !patch.valid.empty();
  if (use_mask) {
    const int r = o.gradient.SupportRadius();
    cv::erode(patch.valid, ws->mask,
              cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
  } else {
    ws->mask.release();
  }
  const int rows = patch.image.rows, cols = patch.image.cols;
  ws->values.clear();
  for (int y = 0; y < rows; ++y) {
    const float* m = ws->magnitude.ptr<float>(y);
    const uint8_t* k = use_mask ? ws->mask.ptr<uint8_t>(y) : nullptr;
    for (int x = 0; x < cols; ++x) {
      if (!k || k[x]) ws->values.push_back(m[x]);
    }
  }
  ws->foreground.create(rows, cols, CV_8UC1);
  if (ws->values.empty()) {
    ws->foreground.setTo(0);
    return;
  }
  const size_t n = ws->values.size();
  double q = o.foreground_quantile;
  if (o.quantile_reference_gsd_m > 0) {
    const double scale = o.gsd_m_per_px / o.quantile_reference_gsd_m;
    if (scale < 1.0) q = std::max(q * scale, kMinQuantile);
  }
  const double rank = std::ceil((1.0 - q) * static_cast<double>(n) - 1e-9) - 1;
  const size_t k = static_cast<size_t>(std::clamp(rank, 0.0, static_cast<double>(n - 1)));
  std::nth_element(ws->values.begin(), ws->values.begin() + static_cast<std::ptrdiff_t>(k),
                   ws->values.end());
  const float threshold = ws->values[k];
  for (int y = 0; y < rows; ++y) {
    const float* m = ws->magnitude.ptr<float>(y);
    const uint8_t* mk = use_mask ? ws->mask.ptr<uint8_t>(y) : nullptr;
    uint8_t* f = ws->foreground.ptr<uint8_t>(y);
    for (int x = 0; x < cols; ++x) f[x] = (m[x] > threshold && (!mk || mk[x])) ? 255 : 0;
  }
}

int MorphShape(ClosingShape shape) {
  switch (shape) {
    case ClosingShape::kCross:
      return cv::MORPH_CROSS;
    case ClosingShape::kRect:
      return cv::MORPH_RECT;
    case ClosingShape::kEllipse:
      return cv::MORPH_ELLIPSE;
  }
  return cv::MORPH_CROSS;
}

// The components of blob `label`'s own (unclosed) foreground inside `box`
// after a closing with a split_closing_px square, restricted to the blob,
// into ws->part_labels / part_stats (box coordinates). False when the blob
// is a single component.
bool SplitBlob(const SegmentationOptions& o, int label, const cv::Rect& box, Workspace* ws) {
  ws->part.create(box.size(), CV_8UC1);
  for (int y = 0; y < box.height; ++y) {
    const int* l = ws->labels.ptr<int>(box.y + y) + box.x;
    const uint8_t* f = ws->foreground.ptr<uint8_t>(box.y + y) + box.x;
    uint8_t* p = ws->part.ptr<uint8_t>(y);
    for (int x = 0; x < box.width; ++x) p[x] = (l[x] == label && f[x]) ? 255 : 0;
  }
  if (ws->split_element.rows != o.split_closing_px) {
    ws->split_element =
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.split_closing_px, o.split_closing_px));
  }
  cv::morphologyEx(ws->part, ws->part_closed, cv::MORPH_CLOSE, ws->split_element, cv::Point(-1, -1),
                   1, cv::BORDER_CONSTANT, cv::Scalar(0));
  for (int y = 0; y < box.height; ++y) {
    const int* l = ws->labels.ptr<int>(box.y + y) + box.x;
    uint8_t* p = ws->part_closed.ptr<uint8_t>(y);
    for (int x = 0; x < box.width; ++x) p[x] = l[x] == label ? p[x] : 0;
  }
  const int n = cv::connectedComponentsWithStats(ws->part_closed, ws->part_labels, ws->part_stats,
                                                 ws->part_centroids, 8, CV_32S);
  return n > 2;
}

}  // namespace

void SegmentForeground(const SegmentationOptions& options, const SearchPatch& patch,
                       cv::Mat* foreground) {
  Workspace& ws = ThreadWorkspace();
  Threshold(options, patch, &ws);
  ws.foreground.copyTo(*foreground);
}

void SegmentBlobs(const SegmentationOptions& options, const SearchPatch& patch,
                  std::vector<Blob>* blobs) {
  blobs->clear();
  Workspace& ws = ThreadWorkspace();
  Threshold(options, patch, &ws);
  const int closing_length =
      options.closing_length_px > 0 ? options.closing_length_px : options.closing_size_px;
  if (options.closing_size_px > 1 || closing_length > 1) {
    const cv::Mat element = cv::getStructuringElement(
        MorphShape(options.closing_shape), cv::Size(options.closing_size_px, closing_length));
    cv::morphologyEx(ws.foreground, ws.closed, cv::MORPH_CLOSE, element);
    if (!ws.mask.empty()) cv::bitwise_and(ws.closed, ws.mask, ws.closed);
  } else {
    ws.foreground.copyTo(ws.closed);
  }
  const int n_labels =
      cv::connectedComponentsWithStats(ws.closed, ws.labels, ws.stats, ws.centroids, 8, CV_32S);
  ws.label_sum.assign(n_labels, 0.0);
  for (int y = 0; y < ws.labels.rows; ++y) {
    const int* l = ws.labels.ptr<int>(y);
    const float* m = ws.magnitude.ptr<float>(y);
    for (int x = 0; x < ws.labels.cols; ++x) ws.label_sum[l[x]] += m[x];
  }
  // Sizes in px; the slack keeps 2.25 m^2 / 0.09 m^2 = 25 px from rounding
  // up to 25.000000000000004 and rejecting a 25 px blob.
  constexpr double kSlack = 1e-6;
  const double g = options.gsd_m_per_px;
  const double min_area_px = options.min_area_m2 / (g * g) - kSlack;
  const double min_short_px = options.min_short_side_m / g - kSlack;
  const double min_long_px = options.min_long_side_m / g - kSlack;
  const double max_long_px = options.max_long_side_m / g + kSlack;
  const double max_aspect = patch.source == "stack" ? options.max_stack_aspect_ratio : 0.0;
  const auto passes = [&](int w, int h, int area) {
    const int short_side = std::min(w, h), long_side = std::max(w, h);
    return area >= min_area_px && short_side >= min_short_px && long_side >= min_long_px &&
           long_side <= max_long_px && !(max_aspect > 0 && long_side > max_aspect * short_side);
  };
  const auto add = [&](int left, int top, int w, int h, int area, double magnitude_sum) {
    Blob blob;
    // The inset never shrinks a side below one pixel.
    const double inset_x = std::min(options.box_inset_px, 0.5 * (w - 1));
    const double inset_y = std::min(options.box_inset_px, 0.5 * (h - 1));
    blob.box = Box{left + inset_x, top + inset_y, w - 2 * inset_x, h - 2 * inset_y};
    blob.area_px = area;
    blob.mean_magnitude = magnitude_sum / area;
    blobs->push_back(blob);
  };
  // Upright patch: rows run along the motion, columns across it.
  const bool split = options.split_closing_px > 0;
  const double split_length_px = options.split_length_m / g;
  const double split_width_px = options.split_width_m / g;
  const double part_length_px = options.part_min_length_m / g - kSlack;
  const double part_width_px = options.part_min_width_m / g - kSlack;
  for (int label = 1; label < n_labels; ++label) {
    const int* s = ws.stats.ptr<int>(label);
    const int left = s[cv::CC_STAT_LEFT], top = s[cv::CC_STAT_TOP];
    const int w = s[cv::CC_STAT_WIDTH], h = s[cv::CC_STAT_HEIGHT], area = s[cv::CC_STAT_AREA];
    if (!passes(w, h, area)) continue;
    if (split && (h > split_length_px || w > split_width_px) &&
        SplitBlob(options, label, cv::Rect(left, top, w, h), &ws)) {
      // The parts: components of the blob's own foreground after the small
      // closing; each one a vehicle's size.
      const int parts = ws.part_stats.rows;
      const auto is_part = [&](const int* p) {
        return passes(p[cv::CC_STAT_WIDTH], p[cv::CC_STAT_HEIGHT], p[cv::CC_STAT_AREA]) &&
               p[cv::CC_STAT_HEIGHT] >= part_length_px && p[cv::CC_STAT_WIDTH] >= part_width_px;
      };
      int kept = 0;
      for (int k = 1; k < parts; ++k) kept += is_part(ws.part_stats.ptr<int>(k));
      if (kept >= 2) {
        ws.part_sum.assign(parts, 0.0);
        for (int y = 0; y < h; ++y) {
          const int* l = ws.part_labels.ptr<int>(y);
          const float* m = ws.magnitude.ptr<float>(top + y) + left;
          for (int x = 0; x < w; ++x) ws.part_sum[l[x]] += m[x];
        }
        for (int k = 1; k < parts; ++k) {
          const int* p = ws.part_stats.ptr<int>(k);
          if (!is_part(p)) continue;
          add(left + p[cv::CC_STAT_LEFT], top + p[cv::CC_STAT_TOP], p[cv::CC_STAT_WIDTH],
              p[cv::CC_STAT_HEIGHT], p[cv::CC_STAT_AREA], ws.part_sum[k]);
        }
        continue;
      }
    }
    add(left, top, w, h, area, ws.label_sum[label]);
  }
}

Segmenter::Segmenter(const SegmentationOptions& options) : options_(options) { options_.Check(); }

void Segmenter::Detect(const SearchPatch& patch, std::vector<ScoredBox>* boxes) const {
  thread_local std::vector<Blob> blobs;
  SegmentBlobs(options_, patch, &blobs);
  for (const Blob& blob : blobs) boxes->push_back(ScoredBox{blob.box, 1.0});
}

}  // namespace aerostack
