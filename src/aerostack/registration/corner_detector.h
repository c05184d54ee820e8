// Förstner-Harris corner detection with subpixel refinement (paper Sec. 3.2,
// refs 44/45; METHOD.md item 2.1).
//
// Per pixel the structure tensor M = sum_3x3 [gx^2, gx gy; gx gy, gy^2] of
// Sobel gradients gives the Harris response R = det M - k (tr M)^2 and the
// Förstner roundness q = 4 det M / (tr M)^2. The image is split into square
// cells of side min_distance_px; each cell keeps its strongest pixel with
// R >= quality_level * max R and q >= min_roundness. Cells are then taken in
// order of decreasing response (greedy non-maximum suppression, as in
// cv::goodFeaturesToTrack) while the candidate keeps min_distance_px to every
// accepted corner and to every live track, and the survivors are refined with
// cv::cornerSubPix (Förstner's point closest to all edge lines).
//
// Speed: response, roundness, cell maxima and their positions are computed
// in one fused, vectorised pass over horizontal stripes (cv::parallel_for_)
// whose scratch rows stay in cache; the response image itself is never
// stored. Whether a live track blocks a cell's strongest pixel
// does not depend on the greedy order, so blocked cells are dropped first
// (on a tracked frame most strong corners are tracked already) and only the
// rest are sorted, by a stable radix sort of the responses. All buffers live
// across frames, so there are no per-frame page faults.
#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <vector>

#include "aerostack/registration/registration_options.h"

namespace aerostack {

struct CornerTimings {
  double response_ms = 0;  // fused gradient / tensor / response / cell maxima pass
  double select_ms = 0;    // masking by live tracks and greedy suppression
  double subpix_ms = 0;    // cv::cornerSubPix
};

class CornerDetector {
 public:
  explicit CornerDetector(const RegistrationOptions& options);

  // Detects up to `max_new` corners in `gray` (CV_8UC1) that keep
  // min_distance_px from each other and from every point of `existing`, and
  // appends their subpixel positions to *corners (strongest first). With
  // refine = false the integer pixel positions are appended instead.
  void Detect(const cv::Mat& gray, const std::vector<cv::Point2f>& existing, int max_new,
              std::vector<cv::Point2f>* corners, bool refine = true);
  // The same within `roi` of `gray` (clipped to it): the response is
  // computed on the crop only (identical to the whole image's inside it, as
  // border_px keeps the gradients off the crop's edge), `existing` and the
  // corners are in `gray`'s coordinates and refined on all of `gray`.
  // min_response > 0 replaces quality_level * the crop's maximum response, so
  // that a crop can use the threshold of an earlier whole-image Detect.
  void DetectIn(const cv::Mat& gray, cv::Rect roi, float min_response,
                const std::vector<cv::Point2f>& existing, int max_new,
                std::vector<cv::Point2f>* corners, bool refine = true);

  // Computes Detect's first step (the whole image's response and cell
  // maxima) for `gray` now, while `alongside` runs on the calling thread,
  // which then joins the response's stripes (side_by_side.h: a worker that
  // does not start in time leaves them all to it); the next Detect on this image
  // skips that step. Its results are those of Detect alone: the step
  // depends on the image only.
  void PrepareResponse(const cv::Mat& gray, const std::function<void()>& alongside);

  // Response threshold the last Detect / DetectIn used (0 before any).
  float threshold() const { return threshold_; }

  const CornerTimings& timings() const { return timings_; }

 private:
  // A cell whose strongest pixel no live track blocks; key = ~(bits of its
  // response), so ascending keys are descending responses.
  struct Candidate {
    uint32_t key;
    int32_t cell;
    int32_t pixel;  // y * width + x of the cell's strongest pixel
  };
  // Sorts candidates_ by key, stably.
  void SortCandidates();
  void Resize(cv::Size size);
  // The cell maxima of `gray`, stripes in parallel; `alongside`, if given,
  // runs on the calling thread before it takes stripes too.
  void ComputeCellMaxima(const cv::Mat& gray, const std::function<void()>* alongside = nullptr);
  void ProcessStripe(const cv::Mat& gray, int stripe);

  RegistrationOptions options_;
  cv::Size size_;
  int cell_ = 4;
  int cells_x_ = 0, cells_y_ = 0;
  int cell_rows_per_stripe_ = 8;
  int stripes_ = 0;
  // Per cell its maximum response (0 = no corner) and the pixel holding it
  // (first in raster order among equals), y * width + x.
  std::vector<float> cell_response_;
  std::vector<int32_t> cell_argmax_;
  std::vector<float> stripe_max_;
  // Per stripe scratch: 3 ring rows of horizontally summed tensor entries,
  // one gradient row pair and the per-column maximum over a cell row; and
  // per column the first row of that maximum.
  std::vector<std::vector<float>> scratch_;
  std::vector<std::vector<int32_t>> row_scratch_;
  // Live tracks bucketed by cell (CSR), accepted corner per cell (-1 none).
  std::vector<int32_t> track_cell_start_, track_order_;
  std::vector<int32_t> accepted_in_cell_;
  std::vector<Candidate> candidates_, sort_buffer_;
  std::vector<cv::Point2f> fresh_;
  float threshold_ = 0.f;
  // The image whose cell maxima PrepareResponse computed (null: none), and
  // how long that took.
  const uchar* prepared_ = nullptr;
  cv::Size prepared_size_;
  double prepared_ms_ = 0;
  CornerTimings timings_;
};

}  // namespace aerostack
