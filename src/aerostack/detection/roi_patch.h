// Upright search patches from motion ROIs (paper Sec. 3.3): the oriented
// motion ROI (a motion cluster extended along its direction, METHOD.md item
// 3) is resampled so that the motion direction points up (-v), the
// convention of geometry/homography.h ImageFromUprightPatch that image stacks
// use too. Both detection methods then work on the same kind of patch.
//
//   image pixel x = patch.image_from_patch * (u, v, 1)   (continuous pixels,
//   pixel (c, r) covers [c, c+1) x [r, r+1))
//
// The patch is ceil(roi.width) px wide and ceil(roi.length) px tall and
// centred on roi.center. Pixels are bilinear samples; where the bilinear
// support leaves the frame the patch holds 127 (the paper's out-of-image
// fill) and `valid` is 0, elsewhere `valid` is 255.
#pragma once

#include <opencv2/core/mat.hpp>

#include "aerostack/detection/search_patch.h"
#include "aerostack/geometry/box.h"
#include "aerostack/motion/motion_types.h"

namespace aerostack {

// Largest patch side accepted, px; a longer ROI is a caller bug (motion ROIs
// are a few vehicle lengths).
inline constexpr int kMaxRoiPatchSide = 8192;

// Fills `patch` (image, valid, image_from_patch; source = "roi") from the
// CV_8UC1 frame `gray`. Reuses the patch's buffers when the size is
// unchanged. `patch->cluster` and `patch->stack_id` are left as they are.
void ExtractRoiPatch(const cv::Mat& gray, const OrientedBox& roi, SearchPatch* patch);

// Same for a motion cluster's ROI; sets patch->cluster = cluster_index.
void ExtractRoiPatch(const cv::Mat& gray, const MotionCluster& cluster, int cluster_index,
                     SearchPatch* patch);

}  // namespace aerostack
