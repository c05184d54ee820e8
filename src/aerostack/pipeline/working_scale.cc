#include "aerostack/pipeline/working_scale.h"

#include <algorithm>

namespace aerostack {

double WorkingGsd(const PipelineOptions& options) {
  if (options.working_gsd_m_per_px <= 0) return options.gsd_m_per_px;
  return std::max(options.gsd_m_per_px, options.working_gsd_m_per_px);
}

double WorkingScale(const PipelineOptions& options) {
  return options.gsd_m_per_px / WorkingGsd(options);
}

namespace {

Box Scaled(const Box& b, double sx, double sy) {
  return {b.x * sx, b.y * sy, b.w * sx, b.h * sy};
}

cv::Point2d Scaled(const cv::Point2d& p, double sx, double sy) { return {p.x * sx, p.y * sy}; }

// sx and sy differ by less than one working pixel over the frame, so
// lengths along an arbitrary direction use their mean.
OrientedBox Scaled(const OrientedBox& b, double sx, double sy) {
  const double s = 0.5 * (sx + sy);
  OrientedBox out = b;
  out.center = Scaled(b.center, sx, sy);
  out.length = b.length * s;
  out.width = b.width * s;
  return out;
}

}  // namespace

void ScaleMotion(double sx, double sy, MotionFrame* motion) {
  MotionFrame& m = *motion;
  // H_input = S * H_working * S^-1, S = diag(sx, sy, 1).
  const Homography S(sx, 0, 0, 0, sy, 0, 0, 0, 1);
  const Homography S_inv(1 / sx, 0, 0, 0, 1 / sy, 0, 0, 0, 1);
  m.H_curr_from_prev = Normalized(S * m.H_curr_from_prev * S_inv);
  for (cv::Point2d& p : m.stationary) p = Scaled(p, sx, sy);
  for (MotionVector& v : m.vectors) {
    v.position = Scaled(v.position, sx, sy);
    v.velocity = Scaled(v.velocity, sx, sy);
  }
  for (MotionCluster& c : m.clusters) {
    c.box = Scaled(c.box, sx, sy);
    c.velocity = Scaled(c.velocity, sx, sy);
    c.oriented = Scaled(c.oriented, sx, sy);
    c.roi = Scaled(c.roi, sx, sy);
    c.roi_box = Scaled(c.roi_box, sx, sy);
  }
  m.median_residual_px *= 0.5 * (sx + sy);
}

void MapToInput(double sx, double sy, FrameResult* result) {
  for (Detection& d : result->detections) d.box = Scaled(d.box, sx, sy);
  ScaleMotion(sx, sy, &result->motion);
  // image_from_patch: x_input = S * x_working = S * A * x_patch.
  for (PatchInfo& p : result->patches) {
    for (int j = 0; j < 3; ++j) {
      p.image_from_patch(0, j) *= sx;
      p.image_from_patch(1, j) *= sy;
    }
  }
}

}  // namespace aerostack
