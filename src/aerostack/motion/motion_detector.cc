#include "aerostack/motion/motion_detector.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "aerostack/geometry/ground_speed.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"
#include "aerostack/util/statistics.h"
#include "aerostack/util/timer.h"

namespace aerostack {

namespace {

double BlendDirection(double own_rad, double cluster_rad, double weight) {
  const double x = (1.0 - weight) * std::cos(own_rad) + weight * std::cos(cluster_rad);
  const double y = (1.0 - weight) * std::sin(own_rad) + weight * std::sin(cluster_rad);
  if (x == 0.0 && y == 0.0) return cluster_rad;
  return std::atan2(y, x);
}

const RegistrationOptions& Checked(const RegistrationOptions& registration,
                                   const MotionOptions& motion, double gsd, double fps) {
  registration.Check();
  motion.Check();
  if (!(std::isfinite(gsd) && gsd > 0)) {
    throw Error(
        fmt::format("ground sample distance must be a positive number of m/px, got {}", gsd));
  }
  if (!(std::isfinite(fps) && fps > 0)) {
    throw Error(fmt::format("frame rate must be a positive number of Hz, got {}", fps));
  }
  CheckOption(motion.residual_frames < registration.history_frames, MotionOptions::kSection,
              "residual_frames", motion.residual_frames,
              "must be below registration.history_frames");
  return registration;
}

}  // namespace

MotionDetector::MotionDetector(const RegistrationOptions& registration, const MotionOptions& motion,
                               double gsd_m_per_px, double fps)
    : options_(motion),
      tracks_(Checked(registration, motion, gsd_m_per_px, fps)),
      gsd_m_per_px_(gsd_m_per_px) {
  const double kmh_to_px = PxPerFramePerKmh(gsd_m_per_px, fps);
  min_speed_px_ = motion.min_speed_kmh * kmh_to_px;
  max_speed_px_ = motion.max_speed_kmh * kmh_to_px;
  cluster_distance_px_ = motion.cluster_distance_m / gsd_m_per_px;
  cluster_length_px_ = motion.cluster_length_m / gsd_m_per_px;  // >= distance (Check)
  cluster_velocity_px_ = motion.cluster_speed_kmh * kmh_to_px;
  roi_extend_length_px_ = motion.roi_extend_length_m / gsd_m_per_px;
  roi_extend_width_px_ = motion.roi_extend_width_m / gsd_m_per_px;
}

void MotionDetector::Reset() { tracks_.Reset(); }

bool IsParallax(const cv::Point2d& residual, const cv::Point2d& ground_motion, double cos_angle,
                double max_ratio) {
  const double g2 = ground_motion.dot(ground_motion), r2 = residual.dot(residual);
  if (!(g2 > 0) || r2 > max_ratio * max_ratio * g2) return false;
  const double dot = residual.dot(ground_motion);
  return dot > 0 && dot * dot >= cos_angle * cos_angle * r2 * g2;
}

bool ResidualVelocityConsistent(const cv::Point2d& start, const cv::Point2d& mid,
                                const cv::Point2d& now, int n, int h, double tolerance) {
  AEROSTACK_CHECK(0 < h && h < n);
  const cv::Point2d v = (now - start) * (1.0 / n);
  const cv::Point2d d = (now - mid) * (1.0 / h) - (mid - start) * (1.0 / (n - h));
  return d.x * d.x + d.y * d.y <= tolerance * tolerance * (v.x * v.x + v.y * v.y);
}

bool MotionDetector::Consistent(int track, int n, const cv::Point2d& now,
                                const cv::Point2d& start) const {
  const double tolerance = options_.max_velocity_inconsistency;
  if (tolerance <= 0 || n < 4) return true;
  const int h = n / 2;  // the newer part covers frames t-h..t
  const cv::Point2d mid = Apply(tracks_.H_curr_from(h), cv::Point2d(tracks_.position(track, h)));
  return ResidualVelocityConsistent(start, mid, now, n, h, tolerance);
}

void MotionDetector::Process(const cv::Mat& gray, MotionFrame* out) {
  AEROSTACK_CHECK(out != nullptr);
  Stopwatch total;
  const RegistrationResult reg = tracks_.Process(gray);
  timings_ = {};
  timings_.registration = tracks_.timings();
  Stopwatch watch;
  out->frame_index = reg.frame_index;
  out->registered = reg.registered;
  out->H_curr_from_prev = reg.H_curr_from_prev;
  out->tracked_features = reg.tracked;
  out->homography_inliers = reg.inliers;
  out->median_residual_px = reg.median_residual_px;
  out->stationary.clear();
  out->vectors.clear();
  out->clusters.clear();
  if (options_.parallax_angle_deg > 0 && gray.cols != parallax_width_) {
    parallax_width_ = gray.cols;
    const double altitude_m = options_.parallax_focal_widths * gray.cols * gsd_m_per_px_;
    const double h = options_.parallax_height_m;
    parallax_max_ratio_ = altitude_m > 2 * h ? h / (altitude_m - h) : 1.0;
    parallax_cos_ = std::cos(options_.parallax_angle_deg * std::numbers::pi / 180);
  }
  const bool parallax_test = options_.parallax_angle_deg > 0;
  out->parallax_rejected = 0;
  parallax_flags_.clear();
  if (reg.registered) {
    const int n_max = std::min(options_.residual_frames, tracks_.chain_depth());
    const double min2 = min_speed_px_ * min_speed_px_;
    const double max2 = max_speed_px_ * max_speed_px_;
    for (int i = 0; i < tracks_.size(); ++i) {
      const int length = tracks_.length(i);
      if (length < 1) continue;
      const cv::Point2d p(tracks_.position(i));
      if (length >= options_.min_track_frames) {
        const int n = std::min(length, n_max);
        const cv::Point2d start(tracks_.position(i, n));
        const cv::Point2d mapped = Apply(tracks_.H_curr_from(n), start);
        const cv::Point2d v = (p - mapped) * (1.0 / n);
        const double speed2 = v.x * v.x + v.y * v.y;
        if (std::isfinite(speed2) && speed2 >= min2 && speed2 <= max2 &&
            Consistent(i, n, p, mapped)) {
          const bool parallax = parallax_test && IsParallax(p - mapped, mapped - start,
                                                            parallax_cos_, parallax_max_ratio_);
          parallax_flags_.push_back(parallax);
          out->parallax_rejected += parallax;
          MotionVector& mv = out->vectors.emplace_back();
          mv.track_id = tracks_.id(i);
          mv.position = p;
          mv.velocity = v;
          mv.direction_rad = std::atan2(v.y, v.x);
          mv.track_length = length;
          continue;
        }
      }
      if (tracks_.inlier(i)) out->stationary.push_back(p);
    }
  }
  // A frame with parallax shows it on many tracks (a building's walls and
  // roof give hundreds); below parallax_min_vectors the candidates are
  // vehicles that happen to move along the ground's motion, and stay.
  if (out->parallax_rejected >= options_.parallax_min_vectors && out->parallax_rejected > 0) {
    size_t kept = 0;
    for (size_t j = 0; j < out->vectors.size(); ++j)
      if (!parallax_flags_[j]) out->vectors[kept++] = out->vectors[j];
    out->vectors.resize(kept);
  } else {
    out->parallax_rejected = 0;
  }
  timings_.vectors_ms = watch.ElapsedMs();
  watch.Restart();
  BuildClusters(gray.size(), out);
  if (tracks_.dense_pass()) {
    // Objects with few vectors get denser corners in the next frame.
    hint_points_.clear();
    const int n = static_cast<int>(out->vectors.size());
    for (int i = 0; i < n; ++i) {
      if (options_.dense_hint_max_vectors <= 0 ||
          label_count_[labels_[i]] <= options_.dense_hint_max_vectors) {
        hint_points_.emplace_back(out->vectors[i].position);
      }
    }
    tracks_.SetDenseHints(hint_points_);
  }
  timings_.cluster_ms = watch.ElapsedMs();
  timings_.total_ms = total.ElapsedMs();
}

void MotionDetector::BuildClusters(cv::Size image_size, MotionFrame* out) {
  const int n = static_cast<int>(out->vectors.size());
  positions_.resize(n);
  velocities_.resize(n);
  for (int i = 0; i < n; ++i) {
    positions_[i] = out->vectors[i].position;
    velocities_[i] = out->vectors[i].velocity;
  }
  const int labels = linkage_.Cluster(positions_, velocities_, cluster_distance_px_,
                                      cluster_length_px_, cluster_velocity_px_, &labels_);
  label_count_.assign(labels, 0);
  for (int i = 0; i < n; ++i) ++label_count_[labels_[i]];
  // Clusters keep the order of their smallest member.
  cluster_of_label_.assign(labels, -1);
  for (int i = 0; i < n; ++i) {
    const int l = labels_[i];
    if (label_count_[l] < options_.min_cluster_members) continue;
    if (cluster_of_label_[l] < 0) {
      cluster_of_label_[l] = static_cast<int>(out->clusters.size());
      out->clusters.emplace_back().members.reserve(label_count_[l]);
    }
    out->clusters[cluster_of_label_[l]].members.push_back(i);
    out->vectors[i].cluster = cluster_of_label_[l];
  }
  const Box frame{0, 0, static_cast<double>(image_size.width),
                  static_cast<double>(image_size.height)};
  for (MotionCluster& c : out->clusters) {
    member_positions_.clear();
    vx_.clear();
    vy_.clear();
    for (int m : c.members) {
      member_positions_.push_back(out->vectors[m].position);
      vx_.push_back(out->vectors[m].velocity.x);
      vy_.push_back(out->vectors[m].velocity.y);
    }
    c.box = Pad(BoundingBox(member_positions_), options_.box_padding_px);
    c.velocity = {Median(&vx_), Median(&vy_)};
    c.direction_rad = std::atan2(c.velocity.y, c.velocity.x);
    c.oriented = OrientedBoundingBox(member_positions_, c.direction_rad);
    c.roi = c.oriented;
    c.roi.length += 2.0 * roi_extend_length_px_;
    c.roi.width += 2.0 * roi_extend_width_px_;
    c.roi_box = Intersect(c.roi.Hull(), frame);
    for (int m : c.members) {
      MotionVector& v = out->vectors[m];
      v.direction_rad =
          BlendDirection(v.direction_rad, c.direction_rad, options_.direction_smoothing);
    }
  }
}

}  // namespace aerostack
