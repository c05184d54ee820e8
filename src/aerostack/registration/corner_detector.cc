#include "aerostack/registration/corner_detector.h"

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostack/registration/side_by_side.h"
#include "aerostack/util/error.h"
#include "aerostack/util/timer.h"

// The 8-lane vectors below only live in always-inlined helpers, so no call
// passes them; -Wpsabi would warn about the ABI of such calls without AVX.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace aerostack {

namespace {

typedef float v8f __attribute__((vector_size(32)));
typedef int32_t v8i __attribute__((vector_size(32)));

[[gnu::always_inline]] inline v8f Load8(const float* p) {
  v8f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void Store8(float* p, v8f v) { std::memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline v8f Broadcast8(float x) { return v8f{x, x, x, x, x, x, x, x}; }

}  // namespace

CornerDetector::CornerDetector(const RegistrationOptions& options) : options_(options) {
  options_.Check();
  cell_ = options_.min_distance_px;
}

void CornerDetector::Resize(cv::Size size) {
  if (size == size_) return;
  size_ = size;
  cells_x_ = (size.width + cell_ - 1) / cell_;
  cells_y_ = (size.height + cell_ - 1) / cell_;
  // Stripes of about 32 pixel rows: enough work per task, scratch in cache.
  cell_rows_per_stripe_ = std::max(1, 32 / cell_);
  stripes_ = (cells_y_ + cell_rows_per_stripe_ - 1) / cell_rows_per_stripe_;
  // Buffers only grow, so that crops of changing size (DetectIn) allocate
  // nothing once the largest has been seen. None needs clearing: each pass
  // writes what it reads, and accepted_in_cell_ is all -1 between calls.
  const size_t cells = static_cast<size_t>(cells_x_) * cells_y_;
  cell_response_.resize(cells);
  cell_argmax_.resize(cells);
  accepted_in_cell_.resize(cells, -1);
  track_cell_start_.resize(cells + 1);
  stripe_max_.resize(stripes_);
  const size_t n = static_cast<size_t>(std::max(0, size.width - 2 * options_.border_px));
  if (scratch_.size() < static_cast<size_t>(stripes_)) scratch_.resize(stripes_);
  if (row_scratch_.size() < static_cast<size_t>(stripes_)) row_scratch_.resize(stripes_);
  for (int i = 0; i < stripes_; ++i) {
    if (scratch_[i].size() < 12 * n + 8) scratch_[i].resize(12 * n + 8);
    if (row_scratch_[i].size() < n + 8) row_scratch_[i].resize(n + 8);
  }
}

// Compiled for AVX2 and for the build's baseline; the loader picks the one
// the CPU runs (the results are the same: no FMA, same operation order).
__attribute__((target_clones("avx2", "default"))) void CornerDetector::ProcessStripe(
    const cv::Mat& gray, int stripe) {
  const int cr0 = stripe * cell_rows_per_stripe_;
  const int cr1 = std::min(cells_y_, cr0 + cell_rows_per_stripe_);
  std::fill(cell_response_.begin() + static_cast<size_t>(cr0) * cells_x_,
            cell_response_.begin() + static_cast<size_t>(cr1) * cells_x_, 0.f);
  stripe_max_[stripe] = 0.f;
  const int border = options_.border_px;
  const int y0 = std::max(border, cr0 * cell_);
  const int y1 = std::min(size_.height - border, cr1 * cell_);
  const int xb = border;
  const int xe = size_.width - border;
  if (y0 >= y1 || xb >= xe) return;
  const int n = xe - xb;
  float* s = scratch_[stripe].data();
  float* hxx[3] = {s, s + n, s + 2 * n};
  float* hxy[3] = {s + 3 * n, s + 4 * n, s + 5 * n};
  float* hyy[3] = {s + 6 * n, s + 7 * n, s + 8 * n};
  float* __restrict gx = s + 9 * n;
  float* __restrict gy = gx + n + 2;
  float* __restrict column_max = gy + n + 2;  // max over the rows of one cell row
  int32_t* __restrict column_row = row_scratch_[stripe].data();  // first row of that max
  const float k = static_cast<float>(options_.harris_k);
  const float qmin = static_cast<float>(options_.min_roundness);
  float best = 0.f;
  for (int yy = y0 - 1; yy <= y1; ++yy) {
    const uint8_t* __restrict a = gray.ptr<uint8_t>(yy - 1) + xb - 1;
    const uint8_t* __restrict b = gray.ptr<uint8_t>(yy) + xb - 1;
    const uint8_t* __restrict c = gray.ptr<uint8_t>(yy + 1) + xb - 1;
    for (int j = 0; j < n + 2; ++j) {
      const int dx = (a[j + 1] - a[j - 1]) + 2 * (b[j + 1] - b[j - 1]) + (c[j + 1] - c[j - 1]);
      const int dy = (c[j - 1] + 2 * c[j] + c[j + 1]) - (a[j - 1] + 2 * a[j] + a[j + 1]);
      gx[j] = static_cast<float>(dx);
      gy[j] = static_cast<float>(dy);
    }
    const int slot = (yy - (y0 - 1)) % 3;
    {
      float* __restrict rxx = hxx[slot];
      float* __restrict rxy = hxy[slot];
      float* __restrict ryy = hyy[slot];
      for (int j = 0; j < n; ++j) {
        rxx[j] = gx[j] * gx[j] + gx[j + 1] * gx[j + 1] + gx[j + 2] * gx[j + 2];
        rxy[j] = gx[j] * gy[j] + gx[j + 1] * gy[j + 1] + gx[j + 2] * gy[j + 2];
        ryy[j] = gy[j] * gy[j] + gy[j + 1] * gy[j + 1] + gy[j + 2] * gy[j + 2];
      }
    }
    if (yy < y0 + 1) continue;
    const int y = yy - 1;
    const bool first_row_of_cell = y == y0 || y % cell_ == 0;
    const float* __restrict xx0 = hxx[0];
    const float* __restrict xx1 = hxx[1];
    const float* __restrict xx2 = hxx[2];
    const float* __restrict xy0 = hxy[0];
    const float* __restrict xy1 = hxy[1];
    const float* __restrict xy2 = hxy[2];
    const float* __restrict yy0 = hyy[0];
    const float* __restrict yy1 = hyy[1];
    const float* __restrict yy2 = hyy[2];
    if (first_row_of_cell) {
      std::fill(column_max, column_max + n, 0.f);
      std::fill(column_row, column_row + n, y);
    }
    int j = 0;
    {
      // Eight lanes in GCC's vector extension: AVX registers in the AVX2
      // clone, two SSE registers in the default one (GCC does not if-convert
      // the selects of the scalar loop). Same operations, same order, as the
      // scalar tail below.
      const v8f kv = Broadcast8(k), qv = Broadcast8(qmin), four = Broadcast8(4.f),
                zero = Broadcast8(0.f);
      const v8i row = v8i{y, y, y, y, y, y, y, y};
      for (; j + 8 <= n; j += 8) {
        const v8f sxx = Load8(xx0 + j) + Load8(xx1 + j) + Load8(xx2 + j);
        const v8f sxy = Load8(xy0 + j) + Load8(xy1 + j) + Load8(xy2 + j);
        const v8f syy = Load8(yy0 + j) + Load8(yy1 + j) + Load8(yy2 + j);
        const v8f det = sxx * syy - sxy * sxy;
        const v8f tr = sxx + syy;
        const v8f tr2 = tr * tr;
        const v8f r = det - kv * tr2;
        const v8i keep = (four * det >= qv * tr2) & (r > zero);
        const v8f v = keep ? r : zero;
        // A strictly larger value moves a column's maximum: the first row
        // of equal ones stays.
        const v8f m = Load8(column_max + j);
        const v8i up = v > m;
        Store8(column_max + j, up ? v : m);
        v8i r0;
        std::memcpy(&r0, column_row + j, sizeof r0);
        const v8i r1 = up ? row : r0;
        std::memcpy(column_row + j, &r1, sizeof r1);
      }
    }
    for (; j < n; ++j) {
      const float sxx = xx0[j] + xx1[j] + xx2[j];
      const float sxy = xy0[j] + xy1[j] + xy2[j];
      const float syy = yy0[j] + yy1[j] + yy2[j];
      const float det = sxx * syy - sxy * sxy;
      const float tr2 = (sxx + syy) * (sxx + syy);
      const float r = det - k * tr2;
      const float v = r > 0.f && 4.f * det >= qmin * tr2 ? r : 0.f;
      if (v > column_max[j]) {
        column_max[j] = v;
        column_row[j] = y;
      }
    }
    const bool last_row_of_cell = y == y1 - 1 || (y + 1) % cell_ == 0;
    if (!last_row_of_cell) continue;
    // Per cell its maximum and the first pixel in raster order holding it:
    // the smallest row, then the smallest column.
    const size_t cell_row = static_cast<size_t>(y / cell_) * cells_x_;
    float* row_response = cell_response_.data() + cell_row;
    int32_t* row_argmax = cell_argmax_.data() + cell_row;
    for (int x = xb; x < xe;) {
      const int cx = x / cell_;
      const int x_end = std::min(xe, (cx + 1) * cell_);
      float m = 0.f;
      int my = INT32_MAX, mx = x;
      for (; x < x_end; ++x) {
        const float v = column_max[x - xb];
        const int r = column_row[x - xb];
        if (v > m || (v == m && r < my)) {
          m = v;
          my = r;
          mx = x;
        }
      }
      row_response[cx] = m;
      row_argmax[cx] = (my == INT32_MAX ? y : my) * size_.width + mx;
      best = std::max(best, m);
    }
  }
  stripe_max_[stripe] = best;
}

void CornerDetector::ComputeCellMaxima(const cv::Mat& gray,
                                       const std::function<void()>* alongside) {
  if (alongside != nullptr) {
    // A worker takes stripes while the caller runs `alongside`, then both
    // take the rest, one at a time.
    std::atomic<int> next{0};
    auto take_stripes = [&] {
      for (int s = next.fetch_add(1); s < stripes_; s = next.fetch_add(1)) ProcessStripe(gray, s);
    };
    RunSideBySide(
        [&] {
          (*alongside)();
          take_stripes();
        },
        take_stripes);
    return;
  }
  if (stripes_ == 1) {  // a small crop: no task overhead
    ProcessStripe(gray, 0);
    return;
  }
  cv::parallel_for_(
      cv::Range(0, stripes_),
      [&](const cv::Range& r) {
        for (int s = r.start; s < r.end; ++s) ProcessStripe(gray, s);
      },
      stripes_);
}

void CornerDetector::PrepareResponse(const cv::Mat& gray, const std::function<void()>& alongside) {
  AEROSTACK_CHECK(gray.type() == CV_8UC1);
  prepared_ = nullptr;
  if (gray.cols <= 2 * options_.border_px || gray.rows <= 2 * options_.border_px) {
    alongside();
    return;
  }
  Stopwatch watch;
  Resize(gray.size());
  ComputeCellMaxima(gray, &alongside);
  prepared_ = gray.data;
  prepared_size_ = gray.size();
  prepared_ms_ = watch.ElapsedMs();
}

void CornerDetector::SortCandidates() {
  // Stable LSD radix sort on the 32-bit key in three 11-bit digits; the
  // input is in cell order, so equal keys stay in cell order.
  const size_t n = candidates_.size();
  if (n < 2) return;
  sort_buffer_.resize(n);
  Candidate* from = candidates_.data();
  Candidate* to = sort_buffer_.data();
  for (int shift = 0; shift < 32; shift += 11) {
    uint32_t count[2049] = {};
    for (size_t i = 0; i < n; ++i) ++count[((from[i].key >> shift) & 2047u) + 1];
    if (count[((from[0].key >> shift) & 2047u) + 1] == n) continue;  // one digit value
    for (int d = 0; d < 2048; ++d) count[d + 1] += count[d];
    for (size_t i = 0; i < n; ++i) to[count[(from[i].key >> shift) & 2047u]++] = from[i];
    std::swap(from, to);
  }
  if (from != candidates_.data()) std::copy_n(from, n, candidates_.data());
}

void CornerDetector::Detect(const cv::Mat& gray, const std::vector<cv::Point2f>& existing,
                            int max_new, std::vector<cv::Point2f>* corners, bool refine) {
  DetectIn(gray, cv::Rect(0, 0, gray.cols, gray.rows), 0.f, existing, max_new, corners, refine);
}

void CornerDetector::DetectIn(const cv::Mat& full, cv::Rect roi, float min_response,
                              const std::vector<cv::Point2f>& existing, int max_new,
                              std::vector<cv::Point2f>* corners, bool refine) {
  AEROSTACK_CHECK(full.type() == CV_8UC1 && corners != nullptr);
  timings_ = {};
  roi &= cv::Rect(0, 0, full.cols, full.rows);
  const cv::Mat gray = full(roi);
  const cv::Point2f origin(static_cast<float>(roi.x), static_cast<float>(roi.y));
  threshold_ = 0.f;
  const bool prepared = prepared_ != nullptr && prepared_ == full.data &&
                        prepared_size_ == full.size() && roi.size() == full.size();
  prepared_ = nullptr;
  if (max_new <= 0 || gray.cols <= 2 * options_.border_px || gray.rows <= 2 * options_.border_px) {
    return;
  }
  Stopwatch watch;
  if (prepared) {
    timings_.response_ms = prepared_ms_;
  } else {
    Resize(gray.size());
    ComputeCellMaxima(gray);
    timings_.response_ms = watch.ElapsedMs();
  }
  watch.Restart();

  const float global_max = *std::max_element(stripe_max_.begin(), stripe_max_.end());
  threshold_ = min_response > 0.f ? min_response
                                  : static_cast<float>(options_.quality_level) * global_max;
  if (!(global_max > 0.f)) return;
  const float threshold = threshold_;

  // Bucket the live tracks by cell (counting sort).
  const int cells = cells_x_ * cells_y_;
  std::fill(track_cell_start_.begin(), track_cell_start_.end(), 0);
  auto cell_of = [&](float x, float y) -> int {
    if (!(x >= 0.f && y >= 0.f && x < size_.width && y < size_.height)) return -1;
    return (static_cast<int>(y) / cell_) * cells_x_ + static_cast<int>(x) / cell_;
  };
  // Live tracks up to min_distance_px outside a crop still block its edge
  // cells: they go to the nearest cell, whose neighbours are searched.
  const float md = static_cast<float>(options_.min_distance_px);
  auto track_cell_of = [&](cv::Point2f p) -> int {
    p -= origin;
    if (!(p.x > -md && p.y > -md && p.x < size_.width + md && p.y < size_.height + md)) return -1;
    return cell_of(std::clamp(p.x, 0.f, size_.width - 1.f),
                   std::clamp(p.y, 0.f, size_.height - 1.f));
  };
  for (const auto& p : existing) {
    const int c = track_cell_of(p);
    if (c >= 0) ++track_cell_start_[c + 1];
  }
  for (int c = 0; c < cells; ++c) track_cell_start_[c + 1] += track_cell_start_[c];
  track_order_.resize(track_cell_start_[cells]);
  {
    std::vector<int32_t>& fill = accepted_in_cell_;  // reused as a cursor, reset below
    for (int c = 0; c < cells; ++c) fill[c] = track_cell_start_[c];
    for (size_t i = 0; i < existing.size(); ++i) {
      const int c = track_cell_of(existing[i]);
      if (c >= 0) track_order_[fill[c]++] = static_cast<int32_t>(i);
    }
    std::fill(fill.begin(), fill.end(), -1);
  }

  // Whether a live track blocks a corner is independent of the order in
  // which corners are taken, so the blocked cells are dropped before the
  // sort (most strong corners are tracked already); the rest are sorted by
  // decreasing response, ties by cell, and taken greedily.
  const float md2 = md * md;
  candidates_.clear();
  for (int c = 0; c < cells; ++c) {
    if (!(cell_response_[c] > threshold)) continue;
    const int pixel = cell_argmax_[c];
    const float px = static_cast<float>(pixel % size_.width);
    const float py = static_cast<float>(pixel / size_.width);
    const int cx = c % cells_x_;
    const int cy = c / cells_x_;
    bool free = true;
    for (int ny = std::max(0, cy - 1); free && ny <= std::min(cells_y_ - 1, cy + 1); ++ny) {
      const int row = ny * cells_x_;
      const int t0 = track_cell_start_[row + std::max(0, cx - 1)];
      const int t1 = track_cell_start_[row + std::min(cells_x_ - 1, cx + 1) + 1];
      for (int t = t0; t < t1; ++t) {
        const cv::Point2f q = existing[track_order_[t]] - origin;
        if ((q.x - px) * (q.x - px) + (q.y - py) * (q.y - py) < md2) {
          free = false;
          break;
        }
      }
    }
    if (!free) continue;
    uint32_t bits;
    std::memcpy(&bits, &cell_response_[c], sizeof bits);
    candidates_.push_back({~bits, c, pixel});
  }
  SortCandidates();
  fresh_.clear();
  for (const Candidate& cand : candidates_) {
    if (static_cast<int>(fresh_.size()) >= max_new) break;
    const int c = cand.cell;
    const float px = static_cast<float>(cand.pixel % size_.width);
    const float py = static_cast<float>(cand.pixel / size_.width);
    const int cx = c % cells_x_;
    const int cy = c / cells_x_;
    bool free = true;
    for (int ny = std::max(0, cy - 1); free && ny <= std::min(cells_y_ - 1, cy + 1); ++ny) {
      for (int nx = std::max(0, cx - 1); free && nx <= std::min(cells_x_ - 1, cx + 1); ++nx) {
        const int a = accepted_in_cell_[ny * cells_x_ + nx];
        if (a >= 0) {
          const cv::Point2f& q = fresh_[a];
          if ((q.x - px) * (q.x - px) + (q.y - py) * (q.y - py) < md2) free = false;
        }
      }
    }
    if (!free) continue;
    accepted_in_cell_[c] = static_cast<int32_t>(fresh_.size());
    fresh_.emplace_back(px, py);
  }
  for (auto& p : fresh_) {
    accepted_in_cell_[cell_of(p.x, p.y)] = -1;
    p += origin;
  }
  timings_.select_ms = watch.ElapsedMs();
  watch.Restart();

  // cornerSubPix needs an image of at least 2 * half window + 5 px a side;
  // corners of a smaller one stay at their pixels.
  const int hw = options_.subpix_half_window;
  if (!refine || full.cols < 2 * hw + 5 || full.rows < 2 * hw + 5) {
    corners->insert(corners->end(), fresh_.begin(), fresh_.end());
    return;
  }
  if (!fresh_.empty()) {
    cv::cornerSubPix(full, fresh_, cv::Size(hw, hw), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                      options_.subpix_iterations, options_.subpix_epsilon));
    const float max_x = static_cast<float>(full.cols - 1);
    const float max_y = static_cast<float>(full.rows - 1);
    for (auto& p : fresh_) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
      corners->emplace_back(std::clamp(p.x, 0.f, max_x), std::clamp(p.y, 0.f, max_y));
    }
  }
  timings_.subpix_ms = watch.ElapsedMs();
}

}  // namespace aerostack
