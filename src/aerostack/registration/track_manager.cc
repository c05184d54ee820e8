#include "aerostack/registration/track_manager.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/video/tracking.hpp>

#include "aerostack/registration/side_by_side.h"
#include "aerostack/util/error.h"
#include "aerostack/util/timer.h"

namespace aerostack {

void ApplyThreadSetting(int threads) {
  if (threads > 0 && cv::getNumThreads() != threads) cv::setNumThreads(threads);
}

namespace {

RegistrationOptions DenseOptions(RegistrationOptions options) {
  if (options.DenseMinDistance() > 0) options.min_distance_px = options.DenseMinDistance();
  return options;
}

// The ground-plane test's fit: the options' with its own inlier threshold.
RegistrationOptions PlaneTestOptions(RegistrationOptions options) {
  options.ransac_threshold_px = options.plane_test_px;
  return options;
}

}  // namespace

TrackManager::TrackManager(const RegistrationOptions& options)
    : options_(options),
      hist_len_(options.history_frames),
      corners_(options),
      dense_corners_(DenseOptions(options)),
      plane_options_(PlaneTestOptions(options)) {
  options_.Check();
  chain_.assign(hist_len_, Homography::eye());
}

void TrackManager::DropAllTracks() {
  ids_.clear();
  dense_born_.clear();
  off_plane_.clear();
  lengths_.clear();
  history_.clear();
  inlier_.clear();
  curr_.clear();
  chain_depth_ = 0;
  last_registered_ = false;
  last_H_ = Homography::eye();
  extra_levels_ = 0;
}

void TrackManager::Reset() {
  DropAllTracks();
  dense_hints_.clear();
  has_prev_ = false;
}

void TrackManager::SetDenseHints(const std::vector<cv::Point2f>& points) {
  if (dense_pass()) dense_hints_ = points;
}

void TrackManager::DetectDense(const cv::Mat& gray, const RegistrationResult& result,
                               int budget) {
  Stopwatch watch;
  if (!dense_pass() || dense_hints_.empty() || budget <= 0 ||
      !result.registered || !(corners_.threshold() > 0.f)) {
    dense_hints_.clear();
    return;
  }
  // Mark the tiles within the margin of a hint, then detect in each
  // horizontal run of marked tiles, padded by the border the response needs.
  const int tile = options_.dense_tile_px;
  const int tiles_x = (gray.cols + tile - 1) / tile;
  const int tiles_y = (gray.rows + tile - 1) / tile;
  dense_tiles_.assign(static_cast<size_t>(tiles_x) * tiles_y, 0);
  const double margin = options_.dense_margin_px;
  for (const auto& p : dense_hints_) {
    const cv::Point2d q = Apply(result.H_curr_from_prev, cv::Point2d(p));
    if (!(q.x + margin >= 0 && q.y + margin >= 0 && q.x - margin < gray.cols &&
          q.y - margin < gray.rows)) {
      continue;  // also NaN
    }
    const int x0 = std::max(0, static_cast<int>(std::floor((q.x - margin) / tile)));
    const int x1 = std::min(tiles_x - 1, static_cast<int>(std::floor((q.x + margin) / tile)));
    const int y0 = std::max(0, static_cast<int>(std::floor((q.y - margin) / tile)));
    const int y1 = std::min(tiles_y - 1, static_cast<int>(std::floor((q.y + margin) / tile)));
    for (int ty = y0; ty <= y1; ++ty)
      std::fill_n(dense_tiles_.begin() + static_cast<size_t>(ty) * tiles_x + x0, x1 - x0 + 1, 1);
  }
  dense_hints_.clear();
  // Only live tracks and new corners within reach of a marked tile can block
  // a dense corner; keep those, so that each crop scans few.
  const int pad = options_.border_px;
  const int reach = (pad + options_.DenseMinDistance() + tile - 1) / tile;
  auto near_marked = [&](const cv::Point2f& p) {
    if (!(p.x >= 0.f && p.y >= 0.f && p.x < gray.cols && p.y < gray.rows)) return false;
    const int tx = static_cast<int>(p.x) / tile, ty = static_cast<int>(p.y) / tile;
    for (int y = std::max(0, ty - reach); y <= std::min(tiles_y - 1, ty + reach); ++y)
      for (int x = std::max(0, tx - reach); x <= std::min(tiles_x - 1, tx + reach); ++x)
        if (dense_tiles_[static_cast<size_t>(y) * tiles_x + x]) return true;
    return false;
  };
  // They are bucketed by tile row, and each crop gets those within
  // DenseMinDistance() of it: the corners it may take depend only on the
  // points that near (CornerDetector::DetectIn ignores the others), and
  // scanning every blocker for each of a hundred crops was most of the pass.
  blocker_rows_.resize(tiles_y);
  for (auto& row : blocker_rows_) row.clear();
  auto add_blocker = [&](const cv::Point2f& p) {
    blocker_rows_[std::min(tiles_y - 1, static_cast<int>(p.y) / tile)].push_back(p);
  };
  for (const auto& p : curr_)
    if (near_marked(p)) add_blocker(p);
  for (const auto& p : fresh_)
    if (near_marked(p)) add_blocker(p);
  const float md = static_cast<float>(options_.DenseMinDistance());
  const size_t first_dense = fresh_.size();
  for (int ty = 0; ty < tiles_y; ++ty) {
    const uint8_t* row = dense_tiles_.data() + static_cast<size_t>(ty) * tiles_x;
    for (int tx = 0; tx < tiles_x;) {
      if (!row[tx]) {
        ++tx;
        continue;
      }
      const int run_begin = tx;
      while (tx < tiles_x && row[tx]) ++tx;
      const int left = static_cast<int>(fresh_.size() - first_dense);
      if (left >= budget) break;
      const size_t before = fresh_.size();
      const cv::Rect crop(run_begin * tile - pad, ty * tile - pad,
                          (tx - run_begin) * tile + 2 * pad, tile + 2 * pad);
      const float x0 = crop.x - md, x1 = crop.x + crop.width + md;
      const float y0 = crop.y - md, y1 = crop.y + crop.height + md;
      crop_blockers_.clear();
      for (int r = std::max(0, static_cast<int>(std::floor(y0 / tile)));
           r <= std::min(tiles_y - 1, static_cast<int>(std::floor(y1 / tile))); ++r) {
        for (const cv::Point2f& p : blocker_rows_[r]) {
          if (p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1) crop_blockers_.push_back(p);
        }
      }
      dense_corners_.DetectIn(gray, crop, corners_.threshold(), crop_blockers_, budget - left,
                              &fresh_);
      for (size_t k = before; k < fresh_.size(); ++k) add_blocker(fresh_[k]);
    }
  }
  timings_.dense_detected = static_cast<int>(fresh_.size() - first_dense);
  timings_.dense_ms = watch.ElapsedMs();
}

bool TrackManager::PredictionMissed() {
  if (!(options_.lk_adapt_error_px > 0) || !last_registered_) return false;
  // Every 4th inlier is plenty for a median.
  prediction_errors_.clear();
  const int m = static_cast<int>(good_index_.size());
  for (int j = 0; j < m; j += 4) {
    if (!good_inlier_[j]) continue;
    const cv::Point2d d = cv::Point2d(good_curr_[j]) - Apply(last_H_, cv::Point2d(good_prev_[j]));
    prediction_errors_.push_back(d.x * d.x + d.y * d.y);
  }
  if (prediction_errors_.empty()) return false;
  const auto mid = prediction_errors_.begin() + prediction_errors_.size() / 2;
  std::nth_element(prediction_errors_.begin(), mid, prediction_errors_.end());
  return *mid > options_.lk_adapt_error_px * options_.lk_adapt_error_px;
}

template <typename Excluded>
HomographyEstimate TrackManager::FitWithout(Excluded excluded) {
  fit_prev_.clear();
  fit_curr_.clear();
  const int m = static_cast<int>(good_index_.size());
  for (int j = 0; j < m; ++j) {
    if (excluded(good_index_[j])) continue;
    fit_prev_.push_back(good_prev_[j]);
    fit_curr_.push_back(good_curr_[j]);
  }
  HomographyEstimate est = EstimateHomography(options_, fit_prev_, fit_curr_, size_, &fit_inlier_);
  good_inlier_.assign(m, 0);
  const double t2 = options_.ransac_threshold_px * options_.ransac_threshold_px;
  for (int j = 0, f = 0; j < m; ++j) {
    if (!excluded(good_index_[j])) {
      good_inlier_[j] = f < static_cast<int>(fit_inlier_.size()) && fit_inlier_[f];
      ++f;
    } else if (est.success) {
      const cv::Point2d d = cv::Point2d(good_curr_[j]) -
                            Apply(est.H_curr_from_prev, cv::Point2d(good_prev_[j]));
      good_inlier_[j] = d.x * d.x + d.y * d.y <= t2;
    }
  }
  return est;
}

HomographyEstimate TrackManager::FitHomography() {
  // Tracks from the dense pass crowd the edges of moving objects, whose KLT
  // windows drag them along by a fraction of a pixel, and off-plane tracks
  // moved against the camera motion over the last frames: both would pull
  // the fit, so it comes from the other tracks.
  bool any_dense = false, any_off_plane = false;
  for (int i : good_index_) {
    any_dense |= dense_born_[i] != 0;
    any_off_plane |= off_plane_[i] != 0;
  }
  if (any_off_plane) {
    HomographyEstimate est =
        FitWithout([&](int i) { return dense_born_[i] != 0 || off_plane_[i] != 0; });
    if (est.success) return est;
  }
  if (any_dense) return FitWithout([&](int i) { return dense_born_[i] != 0; });
  return EstimateHomography(options_, good_prev_, good_curr_, size_, &good_inlier_);
}

void TrackManager::TestGroundPlane() {
  const int n = size();
  off_plane_.assign(n, 0);
  const int k = std::min(options_.plane_test_frames, chain_depth_);
  if (k < 1) return;
  // frame_count_ advances after this frame, so until then position(i, k)
  // is the position k + 1 frames back, as for the backward check's
  // candidates.
  const double t2 = options_.plane_test_px * options_.plane_test_px;
  auto misses = [&](const Homography& H, cv::Point2f then, cv::Point2f now) {
    const cv::Point2d d = cv::Point2d(now) - Apply(H, cv::Point2d(then));
    return !(d.x * d.x + d.y * d.y <= t2);
  };
  // Tracks followed for k frames: a robust fit of their k-frame displacement
  // finds the ground plane on its own, so an error of the chained one-frame
  // fits (the first frames of a clip, before this test could act) does not
  // carry over. The fit takes every s-th of them, at most
  // plane_test_fit_tracks, and every one is then tested against it.
  plane_index_.clear();
  for (int i = 0; i < n; ++i) {
    if (lengths_[i] >= k) plane_index_.push_back(i);
  }
  const int long_tracks = static_cast<int>(plane_index_.size());
  const int stride = std::max(1, (long_tracks + options_.plane_test_fit_tracks - 1) /
                                     options_.plane_test_fit_tracks);
  plane_prev_.clear();
  plane_curr_.clear();
  for (int j = 0; j < long_tracks; j += stride) {
    plane_prev_.push_back(position(plane_index_[j], k - 1));
    plane_curr_.push_back(curr_[plane_index_[j]]);
  }
  const HomographyEstimate plane =
      EstimateHomography(plane_options_, plane_prev_, plane_curr_, size_, nullptr);
  if (plane.success) {
    for (int i : plane_index_) off_plane_[i] = misses(plane.H_curr_from_prev, position(i, k - 1), curr_[i]);
  }
  // Younger tracks, and every track if that fit failed: the chained
  // homographies over as many frames as the track has.
  for (int i = 0; i < n; ++i) {
    if (plane.success && lengths_[i] >= k) continue;
    const int depth = std::min(k, lengths_[i]);
    if (depth >= 1) off_plane_[i] = misses(chain_[depth], position(i, depth - 1), curr_[i]);
  }
}

void TrackManager::FindNewCorners(const cv::Mat& gray, const RegistrationResult& result) {
  fresh_.clear();
  // Regular and dense-born tracks have budgets of their own.
  const int dense_live = static_cast<int>(std::count(dense_born_.begin(), dense_born_.end(), 1));
  corners_.Detect(gray, curr_, options_.max_features - (size() - dense_live), &fresh_);
  timings_.corners = corners_.timings();
  fresh_regular_ = fresh_.size();
  DetectDense(gray, result, options_.dense_max_features - dense_live);
}

void TrackManager::StartTracks() {
  for (size_t k = 0; k < fresh_.size(); ++k) {
    const cv::Point2f& p = fresh_[k];
    dense_born_.push_back(k >= fresh_regular_);
    off_plane_.push_back(0);
    ids_.push_back(next_id_++);
    lengths_.push_back(0);
    history_.resize(history_.size() + hist_len_, p);
    inlier_.push_back(0);
    curr_.push_back(p);
  }
}

bool TrackManager::CheckedWhateverTheFit(int i) const {
  const int k = options_.fb_check_subsample;
  return k <= 1 || (ids_[i] + frame_count_) % k == 0;
}

void TrackManager::BackwardKlt(const cv::Point2f* curr, cv::Point2f* back, uchar* status, int n,
                               int levels) const {
  if (n <= 0) return;
  const cv::Size win(options_.lk_window, options_.lk_window);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                  options_.lk_iterations, options_.lk_epsilon);
  // Headers over the caller's arrays: calcOpticalFlowPyrLK writes into them
  // in place.
  const cv::Mat curr_mat(n, 1, CV_32FC2, const_cast<cv::Point2f*>(curr));
  cv::Mat back_mat(n, 1, CV_32FC2, back);
  cv::Mat status_mat(n, 1, CV_8UC1, status);
  cv::calcOpticalFlowPyrLK(pyr_curr_, pyr_prev_, curr_mat, back_mat, status_mat, cv::noArray(), win,
                           levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW, options_.lk_min_eigen);
}

int TrackManager::PredictedLevels(int extra) const {
  const bool predict = options_.predict_motion && last_registered_;
  if (!predict || options_.lk_levels_predicted < 0) return options_.lk_levels;
  return std::min(options_.lk_levels, options_.lk_levels_predicted + extra);
}

double TrackManager::EnsureLevels(std::vector<cv::Mat>* pyramid, int levels) const {
  // With derivatives the pyramid holds an image and its gradients per level.
  const int built = static_cast<int>(pyramid->size()) / 2 - 1;
  if (built >= levels) return 0.0;
  Stopwatch watch;
  const cv::Mat full = (*pyramid)[0].clone();  // the build writes into level 0
  const cv::Size win(options_.lk_window, options_.lk_window);
  cv::buildOpticalFlowPyramid(full, *pyramid, win, levels, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  return watch.ElapsedMs();
}

RegistrationResult TrackManager::Process(const cv::Mat& gray) {
  AEROSTACK_CHECK_MSG(!gray.empty() && gray.type() == CV_8UC1,
                      "TrackManager::Process needs a non-empty CV_8UC1 image");
  ApplyThreadSetting(options_.threads);
  timings_ = {};
  Stopwatch total, watch;
  RegistrationResult result;
  result.frame_index = ++frame_index_;
  if (has_prev_ && gray.size() != size_) Reset();
  size_ = gray.size();

  // The new frame's pyramid and its corner response (for StartTracks)
  // depend on the image alone: the pyramid, a mostly serial step, is built
  // while a worker computes the response. From a prediction the pyramid
  // holds the levels the KLT passes of this frame and the next may start
  // with (lk_levels_predicted and the adaptive level more), not all
  // lk_levels: two of four levels, about 90 % of the cost, and the same
  // count every frame, so that its buffers are reused.
  const cv::Size win(options_.lk_window, options_.lk_window);
  const int build_levels = PredictedLevels(1);  // extra_levels_ is 0 or 1
  corners_.PrepareResponse(gray, [&] {
    Stopwatch pyramid_watch;
    cv::buildOpticalFlowPyramid(gray, pyr_curr_, win, build_levels, true, cv::BORDER_REFLECT_101,
                                cv::BORDER_CONSTANT, false);
    timings_.pyramid_ms = pyramid_watch.ElapsedMs();
  });

  if (has_prev_ && curr_.empty()) result.failure = "no live tracks";
  if (has_prev_ && !curr_.empty()) {
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    options_.lk_iterations, options_.lk_epsilon);
    const int n = size();
    prev_pts_ = curr_;
    fwd_pts_.resize(n);
    const bool predict = options_.predict_motion && last_registered_;
    // KLT's start: the position the previous homography predicts, or the
    // previous position.
    auto start_positions = [&] {
      for (int i = 0; i < n; ++i) {
        const cv::Point2d q = predict ? Apply(last_H_, cv::Point2d(prev_pts_[i]))
                                      : cv::Point2d(prev_pts_[i]);
        fwd_pts_[i] = std::isfinite(q.x) && std::isfinite(q.y)
                          ? cv::Point2f(static_cast<float>(q.x), static_cast<float>(q.y))
                          : prev_pts_[i];
      }
    };
    start_positions();
    // With a prediction, KLT first searches only the top lk_levels_predicted
    // levels' worth of displacement; a frame that does not register that way
    // is tracked again from the prediction with all lk_levels.
    int levels = PredictedLevels(extra_levels_);
    timings_.lk_levels = levels;
    const float max_x = static_cast<float>(size_.width - 1);
    const float max_y = static_cast<float>(size_.height - 1);
    HomographyEstimate est;
    for (;;) {
      // calcOpticalFlowPyrLK silently uses fewer levels than asked for when
      // a pyramid has fewer.
      timings_.pyramid_ms += EnsureLevels(&pyr_prev_, levels) + EnsureLevels(&pyr_curr_, levels);
      watch.Restart();
      cv::calcOpticalFlowPyrLK(pyr_prev_, pyr_curr_, prev_pts_, fwd_pts_, fwd_status_,
                               cv::noArray(), win, levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW,
                               options_.lk_min_eigen);
      timings_.lk_forward_ms += watch.ElapsedMs();
      // Forward survivors (converged, inside the image) give the homography;
      // RANSAC copes with the few bad tracks the backward check would remove.
      watch.Restart();
      good_index_.clear();
      good_prev_.clear();
      good_curr_.clear();
      for (int i = 0; i < n; ++i) {
        if (!fwd_status_[i]) continue;
        const cv::Point2f& p = fwd_pts_[i];
        if (!(p.x >= 0.f && p.y >= 0.f && p.x <= max_x && p.y <= max_y)) continue;
        good_index_.push_back(i);
        good_prev_.push_back(prev_pts_[i]);
        good_curr_.push_back(p);
      }
      // The tracks the backward check takes whatever the fit gives (every
      // one with fb_check_subsample <= 1, else every k-th) are checked
      // beside the fit, a serial step; KLT tracks each point on its own, so
      // the split changes no result.
      early_prev_.clear();
      early_curr_.clear();
      for (int j = 0; j < static_cast<int>(good_index_.size()); ++j) {
        if (!CheckedWhateverTheFit(good_index_[j])) continue;
        early_prev_.push_back(good_prev_[j]);
        early_curr_.push_back(good_curr_[j]);
      }
      early_back_ = early_prev_;
      early_status_.resize(early_curr_.size());
      // A worker takes chunks of them while the caller fits, then the caller
      // takes what is left.
      const int early_n = static_cast<int>(early_curr_.size());
      const int chunks = (early_n + kBackwardChunk - 1) / kBackwardChunk;
      std::atomic<int> next_chunk{0};
      std::atomic<double> early_ms{0};
      const auto check_chunks = [&] {
        Stopwatch early_watch;
        for (int c; (c = next_chunk.fetch_add(1)) < chunks;) {
          const int begin = c * kBackwardChunk, end = std::min(early_n, begin + kBackwardChunk);
          BackwardKlt(early_curr_.data() + begin, early_back_.data() + begin,
                      early_status_.data() + begin, end - begin, levels);
        }
        early_ms.fetch_add(early_watch.ElapsedMs());
      };
      RunSideBySide(
          [&] {
            est = FitHomography();
            check_chunks();
          },
          check_chunks);
      timings_.lk_backward_beside_ms = early_ms.load();
      timings_.homography_ms += watch.ElapsedMs();
      if (est.success) extra_levels_ = PredictionMissed() ? 1 : 0;
      if (est.success || levels >= options_.lk_levels) break;
      levels = options_.lk_levels;
      ++timings_.full_pyramid_retries;
      start_positions();
    }

    // Backward check (t -> t-1) on every track, or with
    // fb_check_subsample = k > 1 only on the tracks that could become motion
    // vectors (residual against the chained homography at least
    // fb_candidate_residual_px over 1, 5 or all kept frames, or not an
    // inlier) plus every k-th other track. The every-k-th ones were checked
    // beside the fit; the others follow here.
    watch.Restart();
    const int m0 = static_cast<int>(good_index_.size());
    good_inlier_.resize(m0, 0);
    check_.assign(m0, 1);
    if (est.success && options_.fb_check_subsample > 1) {
      const double r2 = options_.fb_candidate_residual_px * options_.fb_candidate_residual_px;
      const int depth_max = std::min(chain_depth_ + 1, hist_len_ - 1);
      for (int j = 0; j < m0; ++j) {
        const int i = good_index_[j];
        if (!good_inlier_[j] || CheckedWhateverTheFit(i)) continue;
        const cv::Point2d now(good_curr_[j]);
        bool candidate = false;
        for (int depth : {1, 5, depth_max}) {
          depth = std::min({depth, lengths_[i] + 1, depth_max});
          if (depth < 1) continue;
          const Homography H = est.H_curr_from_prev * chain_[depth - 1];
          const cv::Point2d d = now - Apply(H, cv::Point2d(position(i, depth - 1)));
          if (!(d.x * d.x + d.y * d.y < r2)) candidate = true;
        }
        check_[j] = candidate;
      }
    }
    check_prev_.clear();
    check_curr_.clear();
    for (int j = 0; j < m0; ++j) {
      if (!check_[j] || CheckedWhateverTheFit(good_index_[j])) continue;
      check_prev_.push_back(good_prev_[j]);
      check_curr_.push_back(good_curr_[j]);
    }
    back_pts_ = check_prev_;
    back_status_.resize(check_curr_.size());
    BackwardKlt(check_curr_.data(), back_pts_.data(), back_status_.data(),
                static_cast<int>(check_curr_.size()), levels);
    timings_.lk_backward_ms = watch.ElapsedMs();
    timings_.backward_checked = static_cast<int>(check_curr_.size() + early_curr_.size());

    // Drop the tracks that fail the forward-backward check.
    watch.Restart();
    const float max_fb2 = static_cast<float>(options_.max_fb_error_px * options_.max_fb_error_px);
    int kept = 0, dropped_inliers = 0;
    for (int j = 0, c = 0, e = 0; j < m0; ++j) {
      if (check_[j]) {
        bool returned;  // status and the distance back
        cv::Point2f d;
        if (CheckedWhateverTheFit(good_index_[j])) {
          returned = early_status_[e] != 0;
          d = early_back_[e] - early_prev_[e];
          ++e;
        } else {
          returned = back_status_[c] != 0;
          d = back_pts_[c] - check_prev_[c];
          ++c;
        }
        if (!(returned && d.x * d.x + d.y * d.y <= max_fb2)) {
          dropped_inliers += good_inlier_[j] != 0;
          continue;
        }
      }
      good_index_[kept] = good_index_[j];
      good_prev_[kept] = good_prev_[j];
      good_curr_[kept] = good_curr_[j];
      good_inlier_[kept] = good_inlier_[j];
      ++kept;
    }
    good_index_.resize(kept);
    good_prev_.resize(kept);
    good_curr_.resize(kept);
    good_inlier_.resize(kept);
    result.tracked = kept;
    timings_.bookkeeping_ms = watch.ElapsedMs();
    // More than 1% of the inliers failed the backward check: they may have
    // bent the fit, so refit without them [GUESS: EgTest01 frame 1316 needs it].
    if (est.success && dropped_inliers * 100 > est.inliers) {
      watch.Restart();
      est = FitHomography();
      timings_.homography_ms += watch.ElapsedMs();
    }

    watch.Restart();
    if (est.success) {
      result.registered = true;
      result.H_curr_from_prev = est.H_curr_from_prev;
      result.inliers = est.inliers;
      result.median_residual_px = est.median_residual_px;
      // Keep the surviving tracks, in order, and append their new position.
      const int m = result.tracked;
      const int slot = Slot(frame_count_);
      ids_next_.resize(m);
      dense_born_next_.resize(m);
      lengths_next_.resize(m);
      history_next_.resize(static_cast<size_t>(m) * hist_len_);
      inlier_.resize(m);
      curr_.resize(m);
      for (int j = 0; j < m; ++j) {
        const int i = good_index_[j];
        ids_next_[j] = ids_[i];
        dense_born_next_[j] = dense_born_[i];
        lengths_next_[j] = lengths_[i] + 1;
        std::copy_n(history_.begin() + static_cast<size_t>(i) * hist_len_, hist_len_,
                    history_next_.begin() + static_cast<size_t>(j) * hist_len_);
        history_next_[static_cast<size_t>(j) * hist_len_ + slot] = good_curr_[j];
        inlier_[j] = good_inlier_[j];
        curr_[j] = good_curr_[j];
      }
      ids_.swap(ids_next_);
      dense_born_.swap(dense_born_next_);
      lengths_.swap(lengths_next_);
      history_.swap(history_next_);
      chain_depth_ = std::min(chain_depth_ + 1, hist_len_ - 1);
      for (int k = chain_depth_; k >= 1; --k) {
        Homography H = est.H_curr_from_prev * chain_[k - 1];
        chain_[k] = H * (1.0 / H(2, 2));
      }
      last_registered_ = true;
      last_H_ = est.H_curr_from_prev;
    } else {
      result.failure = est.failure;
      result.tracked = est.correspondences;
      DropAllTracks();
    }
    timings_.bookkeeping_ms += watch.ElapsedMs();
  }
  if (!result.registered && has_prev_) DropAllTracks();

  // The ground-plane test and the search for new corners read the kept
  // tracks and write apart, and both are mostly serial: they run side by
  // side, and the new tracks are appended after both.
  watch.Restart();
  RunSideBySide([&] { FindNewCorners(gray, result); },
                [&] {
                  if (!result.registered) return;
                  Stopwatch plane_watch;
                  TestGroundPlane();
                  timings_.plane_test_ms = plane_watch.ElapsedMs();
                });
  const int before = size();
  StartTracks();
  result.detected = size() - before;
  timings_.detect_ms = watch.ElapsedMs();

  std::swap(pyr_prev_, pyr_curr_);
  has_prev_ = true;
  ++frame_count_;
  timings_.total_ms = total.ElapsedMs();
  return result;
}

}  // namespace aerostack
