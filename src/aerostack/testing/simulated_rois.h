// Test and benchmark support (not part of aerostack_detection; include it only
// from targets that link aerostack_simulation): motion-ROI-like upright
// patches around the ground-truth moving vehicles of a simulated frame, so
// segmentation and detection can be scored against exact ground truth
// without running motion detection.
//
// The ROI is the vehicle's oriented body box along its heading, extended like
// a motion ROI (METHOD.md item 3 [GUESS]): by extend_along_m forward and
// backward and extend_across_m to each side.
#pragma once

#include <cmath>
#include <vector>

#include "aerostack/detection/roi_patch.h"
#include "aerostack/detection/search_patch.h"
#include "aerostack/geometry/box.h"
#include "aerostack/geometry/homography.h"
#include "aerostack/geometry/pixel_convention.h"
#include "aerostack/simulation/simulator.h"

namespace aerostack::testing {

struct SimulatedRoiOptions {
  double gsd_m_per_px = 0.3;
  double extend_along_m = 2.5;   // 0.5 * L_veh (5 m)
  double extend_across_m = 0.5;  // 0.25 * W_veh (2 m)
  // Only vehicles showing at least this fraction of their body are used.
  double min_visible_fraction = 0.9;
};

struct SimulatedRoi {
  SearchPatch patch;
  int object_id = -1;
  Box truth;                // the vehicle's body box in patch coordinates
  std::vector<Box> others;  // other visible vehicles' body boxes in the patch
};

// Body polygon in the project's continuous pixel convention
// (geometry/pixel_convention.h).
inline std::vector<cv::Point2d> ContinuousPolygon(const SimulatedObject& object) {
  std::vector<cv::Point2d> polygon = object.body_polygon;
  for (cv::Point2d& p : polygon) p = ContinuousFromCentred(p);
  return polygon;
}

inline Box PatchBox(const Affine2& patch_from_image, const std::vector<cv::Point2d>& polygon) {
  std::vector<cv::Point2d> mapped;
  mapped.reserve(polygon.size());
  for (const cv::Point2d& p : polygon) mapped.push_back(Apply(patch_from_image, p));
  return BoundingBox(mapped);
}

// Appends one ROI per moving, considered (not do-not-care) vehicle of
// `frame` that is visible enough.
inline void MakeSimulatedRois(const SimulatedRoiOptions& options, const SimulatedFrame& frame,
                              std::vector<SimulatedRoi>* rois) {
  for (const SimulatedObject& object : frame.objects) {
    if (!object.moving || !object.gt.consider || object.body_polygon.size() < 3) continue;
    if (object.visible_pixels < options.min_visible_fraction * object.body_pixels) continue;
    const std::vector<cv::Point2d> polygon = ContinuousPolygon(object);
    OrientedBox roi = OrientedBoundingBox(polygon, object.heading_rad);
    roi.length += 2 * options.extend_along_m / options.gsd_m_per_px;
    roi.width += 2 * options.extend_across_m / options.gsd_m_per_px;
    SimulatedRoi out;
    ExtractRoiPatch(frame.image, roi, &out.patch);
    out.object_id = object.gt.id;
    const Affine2 patch_from_image = Invert(out.patch.image_from_patch);
    out.truth = PatchBox(patch_from_image, polygon);
    const Box patch_area{0, 0, double(out.patch.image.cols), double(out.patch.image.rows)};
    for (const SimulatedObject& other : frame.objects) {
      if (&other == &object || other.visible_pixels == 0 || other.body_polygon.size() < 3) continue;
      const Box b = PatchBox(patch_from_image, ContinuousPolygon(other));
      if (IntersectionArea(b, patch_area) > 0) out.others.push_back(b);
    }
    rois->push_back(std::move(out));
  }
}

}  // namespace aerostack::testing
