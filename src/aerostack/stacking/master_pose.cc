#include <tuple>

#include "aerostack/stacking/stack_manager_impl.h"

namespace aerostack {

using stacking_internal::CircularMedian;
using stacking_internal::Finite;
using stacking_internal::Rotate;

std::pair<cv::Point2d, double> StackManager::Impl::MedianVelocity(const MotionFrame& motion,
                                                                  const std::vector<int>& indices,
                                                                  double fallback) {
  xs.clear();
  ys.clear();
  for (int i : indices) {
    xs.push_back(motion.vectors[i].velocity.x);
    ys.push_back(motion.vectors[i].velocity.y);
  }
  const cv::Point2d v(Median(&xs), Median(&ys));
  const double direction =
      cv::norm(v) >= options.min_speed_for_direction_px ? std::atan2(v.y, v.x) : fallback;
  return {v, direction};
}

double StackManager::Impl::SourceDirection(const MotionVector& v, double theta_source) const {
  return options.use_master_direction ? theta_source : v.direction_rad;
}

StackManager::Impl::Pose StackManager::Impl::MedianPose(double reference_angle) {
  Pose pose;
  pose.angle = CircularMedian(as, reference_angle, &scratch);
  xs.clear();
  ys.clear();
  for (const cv::Point2d& p : suggested) {
    xs.push_back(p.x);
    ys.push_back(p.y);
  }
  pose.position = cv::Point2d(Median(&xs), Median(&ys));
  xs.clear();
  ys.clear();
  for (size_t j = 0; j < suggested.size(); ++j) {
    xs.push_back(cv::norm(suggested[j] - pose.position));
    ys.push_back(std::abs(WrapAngle(as[j] - pose.angle)));
  }
  pose.position_mad = Median(&xs);
  pose.angle_mad = Median(&ys);
  return pose;
}

bool StackManager::Impl::ReleaseOutliers(const MotionFrame& motion, int m, const Pose& pose) {
  const double limit = options.release_distance_px;
  if (!(limit > 0)) return false;
  size_t far = 0;
  for (const cv::Point2d& p : suggested) far += cv::norm(p - pose.position) > limit;
  const size_t kept = suggested.size() - far;
  if (far == 0 || far >= kept || static_cast<int>(kept) < options.gate_min_vectors) return false;
  size_t out = 0;
  for (size_t j = 0; j < suggested.size(); ++j) {
    if (cv::norm(suggested[j] - pose.position) > limit) {
      const int64_t track = motion.vectors[related[j]].track_id;
      Unlink(track);
      released_by[track] = infos[m].id;
      continue;
    }
    related[out] = related[j];
    suggested[out] = suggested[j];
    as[out] = as[j];
    ++out;
  }
  related.resize(out);
  suggested.resize(out);
  as.resize(out);
  return true;
}

std::pair<cv::Point2d, double> StackManager::Impl::Suggest(const MotionFrame& motion, int m) {
  const auto velocity_direction = MedianVelocity(motion, related, infos[m].direction_rad);
  suggested.clear();
  as.clear();
  for (int i : related) {
    const MotionVector& v = motion.vectors[i];
    const Link& link = links.at(v.track_id);
    const double theta = SourceDirection(v, velocity_direction.second);
    suggested.push_back(v.position + Rotate(link.offset, theta));
    as.push_back(theta + link.dtheta);
  }
  return velocity_direction;
}

bool StackManager::Impl::UpdatePose(const MotionFrame& motion, int m) {
  MasterInfo& info = infos[m];
  related.clear();
  for (int64_t t : info.track_ids) related.push_back(index_of_track.at(t));
  auto [velocity, theta_source] = Suggest(motion, m);
  Pose pose = MedianPose(info.direction_rad);
  if (ReleaseOutliers(motion, m, pose)) {
    // Velocity, direction and pose of the rest alone.
    std::tie(velocity, theta_source) = Suggest(motion, m);
    pose = MedianPose(info.direction_rad);
  }
  info.velocity = velocity;
  states[m].theta_source = theta_source;
  info.position = pose.position;
  info.direction_rad = pose.angle;
  info.image_from_stack = ImageFromUprightPatch(pose.position, pose.angle, options.AreaWidthPx(),
                                                options.AreaLengthPx());
  return static_cast<int>(related.size()) >= options.gate_min_vectors &&
         pose.position_mad <= options.gate_max_position_mad_px &&
         pose.angle_mad <= options.gate_max_angle_mad_deg * M_PI / 180.0;
}

}  // namespace aerostack
