// Independent motion detection, one frame at a time (paper Sec. 3.2; METHOD.md
// items 2.3 and 3).
//
// Per frame: feature tracking and registration (registration/track_manager.h)
// give H_curr_from_prev and track histories. For every track followed for
// n_min = min_track_frames frames the residual (object) velocity over
// n = min(length, residual_frames) frames is
//   v = (p_t - H_{t<-t-n} * p_{t-n}) / n   [px/frame],
// with H_{t<-t-n} the chained frame-to-frame homographies. Tracks with
// min_speed <= |v| <= max_speed are motion vectors; the others that fit the
// homography are stationary features. Motion vectors are grouped by
// single-linkage clustering on position and velocity (clustering.h); clusters
// with >= min_cluster_members vectors get a padded box, the component-wise
// median velocity and its direction, the oriented box of the members along
// that direction, and the motion ROI (the oriented box extended along and
// across the motion) with its axis-aligned hull clipped to the frame. Each
// member's direction is blended with its cluster's direction.
//
// Tracks whose residual runs along the ground's own image motion, and is
// short enough for a static point above the ground (walls, roofs: plane +
// parallax, motion.parallax_angle_deg), are no motion vectors when the frame
// holds at least motion.parallax_min_vectors of them.
//
// An unregistered frame (see registration) has no motion vectors and no
// clusters; the tracks restart from that frame.
#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

#include "aerostack/motion/clustering.h"
#include "aerostack/motion/motion_options.h"
#include "aerostack/motion/motion_types.h"
#include "aerostack/registration/registration_options.h"
#include "aerostack/registration/track_manager.h"

namespace aerostack {

struct MotionTimings {
  RegistrationTimings registration;
  double vectors_ms = 0;  // residual velocities
  double cluster_ms = 0;  // single linkage + cluster geometry
  double total_ms = 0;
};

// Residual positions of one track in the current frame: `start` n frames
// back, `mid` h frames back (0 < h < n) and `now`. True iff the velocity of
// the newer part, (now - mid) / h, and of the older part,
// (mid - start) / (n - h), differ by at most tolerance times the speed
// |now - start| / n (motion.max_velocity_inconsistency).
bool ResidualVelocityConsistent(const cv::Point2d& start, const cv::Point2d& mid,
                                const cv::Point2d& now, int n, int h, double tolerance);

// The parallax test of motion.parallax_angle_deg: true iff `residual` (a
// track's position minus where the ground homography puts its start) lies
// within the angle whose cosine is cos_angle of `ground_motion` (the image
// displacement of the ground point at the track's start over the same
// frames), pointing the same way, and is at most max_ratio times as long.
bool IsParallax(const cv::Point2d& residual, const cv::Point2d& ground_motion, double cos_angle,
                double max_ratio);

class MotionDetector {
 public:
  // Throws aerostack::Error for invalid options, a non-positive or
  // non-finite gsd_m_per_px (m/px) or fps (Hz).
  MotionDetector(const RegistrationOptions& registration, const MotionOptions& motion,
                 double gsd_m_per_px, double fps);

  // Consumes the next frame (CV_8UC1, constant size) and fills *out.
  void Process(const cv::Mat& gray, MotionFrame* out);
  // Drops all tracks (e.g. after an unregistered frame or a scene cut); the
  // next frame is unregistered and starts new tracks.
  void Reset();

  // Thresholds in image units derived from the options.
  double min_speed_px_per_frame() const { return min_speed_px_; }
  double max_speed_px_per_frame() const { return max_speed_px_; }
  double cluster_distance_px() const { return cluster_distance_px_; }
  double cluster_velocity_px_per_frame() const { return cluster_velocity_px_; }

  const TrackManager& tracks() const { return tracks_; }
  const MotionTimings& timings() const { return timings_; }

 private:
  void BuildClusters(cv::Size image_size, MotionFrame* out);
  // Velocity consistency (motion.max_velocity_inconsistency) of track
  // `track` whose residual over n frames runs from `start` (its position n
  // frames back mapped to the current frame) to `now`.
  bool Consistent(int track, int n, const cv::Point2d& now, const cv::Point2d& start) const;

  MotionOptions options_;
  TrackManager tracks_;
  std::vector<cv::Point2f> hint_points_;
  double min_speed_px_, max_speed_px_;
  double cluster_distance_px_, cluster_length_px_, cluster_velocity_px_;
  double roi_extend_length_px_, roi_extend_width_px_;
  SingleLinkage linkage_;
  std::vector<cv::Point2d> positions_, velocities_;
  std::vector<int> labels_, cluster_of_label_, label_count_;
  std::vector<cv::Point2d> member_positions_;
  std::vector<double> vx_, vy_;
  MotionTimings timings_;
  double gsd_m_per_px_;
  int parallax_width_ = -1;  // image width the parallax limits are for
  double parallax_max_ratio_ = 0, parallax_cos_ = 1;
  std::vector<char> parallax_flags_;  // per out->vectors entry, this frame
};

}  // namespace aerostack
