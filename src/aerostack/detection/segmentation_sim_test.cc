// Segmentation on simulated motion ROIs (exact ground truth): recall floors
// that a broken stage (wrong patch mapping, inverted threshold, filter in the
// wrong units) fails. The whole ROI taken as one box reaches IoU ~0.3 with
// the vehicle (see bench/segmentation_bench.cc), so the floors at IoU >= 0.5
// and on the mean IoU are what a working segmentation must beat.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "aerostack/detection/postprocess.h"
#include "aerostack/detection/segmentation.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/testing/simulated_rois.h"

namespace aerostack {
namespace {

struct Recall {
  int rois = 0;
  double image_recall_01 = 0;  // best blob, mapped to the image, IoU >= 0.1 with the GT box
  double patch_recall_05 = 0;  // best blob IoU >= 0.5 with the body box in the patch
  double mean_patch_iou = 0;
};

Recall Measure(const std::string& preset, int frames, const SegmentationOptions& options) {
  SimulationOptions so;
  so.preset = preset;
  so.frames = frames;
  Simulator simulator(so);
  testing::SimulatedRoiOptions ro;
  ro.gsd_m_per_px = so.gsd_m_per_px;
  const Segmenter segmenter(options);
  Recall r;
  SimulatedFrame frame;
  std::vector<testing::SimulatedRoi> rois;
  std::vector<ScoredBox> boxes;
  int hits_01 = 0, hits_05 = 0;
  double iou_sum = 0;
  while (simulator.Next(&frame)) {
    if (frame.index % 4 != 0) continue;
    rois.clear();
    testing::MakeSimulatedRois(ro, frame, &rois);
    for (const testing::SimulatedRoi& roi : rois) {
      const auto object =
          std::find_if(frame.objects.begin(), frame.objects.end(),
                       [&](const SimulatedObject& o) { return o.gt.id == roi.object_id; });
      boxes.clear();
      segmenter.Detect(roi.patch, &boxes);
      std::vector<Detection> detections;
      ToImageDetections(roi.patch, boxes, segmenter.method_name(), &detections);
      double best_image = 0, best_patch = 0;
      for (const Detection& d : detections)
        best_image = std::max(best_image, IoU(d.box, object->gt.box));
      for (const ScoredBox& b : boxes) best_patch = std::max(best_patch, IoU(b.box, roi.truth));
      hits_01 += best_image >= 0.1;
      hits_05 += best_patch >= 0.5;
      iou_sum += best_patch;
      ++r.rois;
    }
  }
  const double n = std::max(1, r.rois);
  r.image_recall_01 = hits_01 / n;
  r.patch_recall_05 = hits_05 / n;
  r.mean_patch_iou = iou_sum / n;
  std::printf(
      "%s, %d frames, gradient %s: %d ROIs, image recall@0.1 %.3f, patch recall@0.5 %.3f, "
      "mean patch IoU %.3f\n",
      preset.c_str(), frames, std::string(ToString(options.gradient.op)).c_str(), r.rois,
      r.image_recall_01, r.patch_recall_05, r.mean_patch_iou);
  return r;
}

TEST(SegmentationOnSimulatedRois, CalmRecallFloor) {
  // Measured with the defaults (clbp): 91 ROIs, 0.989 / 0.813 / 0.601.
  const Recall r = Measure("calm", 100, SegmentationOptions());
  ASSERT_GE(r.rois, 50);
  EXPECT_GE(r.image_recall_01, 0.9);
  EXPECT_GE(r.patch_recall_05, 0.65);
  EXPECT_GE(r.mean_patch_iou, 0.5);
}

TEST(SegmentationOnSimulatedRois, UrbanRecallFloor) {
  // Measured with the defaults (clbp): 83 ROIs, 0.928 / 0.482 / 0.434.
  const Recall r = Measure("urban", 32, SegmentationOptions());
  ASSERT_GE(r.rois, 50);
  EXPECT_GE(r.image_recall_01, 0.8);
  EXPECT_GE(r.patch_recall_05, 0.35);
  EXPECT_GE(r.mean_patch_iou, 0.37);
}

}  // namespace
}  // namespace aerostack
