// Segmentation benchmark (paper Sec. 3.3, METHOD.md item 4): which gradient
// magnitude operator (LBP, Sobel, CLBP) segments vehicles best in motion ROIs,
// and how fast.
//
// Simulated frames of the given presets are cut into motion-ROI-like upright
// patches around every ground-truth moving vehicle (oriented body box along
// the heading, extended by 2.5 m forward/backward and 0.5 m to the sides, as
// METHOD.md item 3 extends motion clusters). Every operator segments the same
// patches; per operator the benchmark prints
//   recall@0.1 / recall@0.5: fraction of vehicles whose best blob has
//                            IoU >= 0.1 / 0.5 with the vehicle's body box,
//   mean IoU:                mean over vehicles of that best IoU,
//   false blobs / ROI:       blobs with IoU < 0.1 to every vehicle in the ROI,
//   time / ROI:              Segmenter::Detect, one thread (best of 3 runs).
// A reference row "ROI box" scores the whole ROI as the detection, and two
// LBP parameter variants (t = 2 grey levels, R = 1 px) are scored as well.
//
// Usage: segmentation_bench [--presets urban,calm,texture] [--frames 120]
//                           [--every 4] [--seed 1] [--extend-along 2.5]
//                           [--extend-across 0.5] [--quantile 0.15]
//                           [--closing 3] [--inset 1]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "aerostack/detection/segmentation.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/testing/simulated_rois.h"
#include "aerostack/util/timer.h"
#include "report_errors.h"

namespace aerostack {
namespace {

struct Variant {
  std::string name;
  SegmentationOptions options;
};

struct Scores {
  int vehicles = 0;
  int hits_01 = 0, hits_05 = 0;
  double iou_sum = 0;
  int false_blobs = 0;
  double ms_per_roi = 0;
};

Scores Evaluate(const Variant& variant, const std::vector<testing::SimulatedRoi>& rois) {
  const Segmenter segmenter(variant.options);
  Scores s;
  std::vector<ScoredBox> boxes;
  double best_ms = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    Stopwatch watch;
    for (const testing::SimulatedRoi& roi : rois) {
      boxes.clear();
      segmenter.Detect(roi.patch, &boxes);
    }
    best_ms = std::min(best_ms, watch.ElapsedMs());
  }
  s.ms_per_roi = rois.empty() ? 0 : best_ms / rois.size();
  for (const testing::SimulatedRoi& roi : rois) {
    boxes.clear();
    segmenter.Detect(roi.patch, &boxes);
    double best = 0;
    for (const ScoredBox& b : boxes) {
      const double iou = IoU(b.box, roi.truth);
      best = std::max(best, iou);
      bool on_vehicle = iou >= 0.1;
      for (const Box& other : roi.others) on_vehicle = on_vehicle || IoU(b.box, other) >= 0.1;
      s.false_blobs += !on_vehicle;
    }
    ++s.vehicles;
    s.hits_01 += best >= 0.1;
    s.hits_05 += best >= 0.5;
    s.iou_sum += best;
  }
  return s;
}

int Main(int argc, char** argv) {
  CLI::App app("segmentation benchmark: LBP vs Sobel vs CLBP in simulated motion ROIs");
  std::string presets = "urban,calm,texture";
  int frames = 120, every = 4, seed = 1;
  testing::SimulatedRoiOptions ro;
  SegmentationOptions base;
  app.add_option("--presets", presets, "comma-separated simulator presets");
  app.add_option("--frames", frames, "frames simulated per preset")->check(CLI::Range(1, 100000));
  app.add_option("--every", every, "use every n-th frame")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "simulator seed");
  app.add_option("--quantile", base.foreground_quantile, "segmentation.foreground_quantile");
  app.add_option("--closing", base.closing_size_px, "segmentation.closing_size_px");
  app.add_option("--inset", base.box_inset_px, "segmentation.box_inset_px");
  app.add_option("--extend-along", ro.extend_along_m, "ROI extension forward and backward, m");
  app.add_option("--extend-across", ro.extend_across_m, "ROI extension to each side, m");
  CLI11_PARSE(app, argc, argv);

  std::vector<Variant> variants;
  for (GradientOperator op :
       {GradientOperator::kLbp, GradientOperator::kSobel, GradientOperator::kClbp}) {
    Variant v;
    v.name = std::string(ToString(op));
    v.options = base;
    v.options.gradient.op = op;
    variants.push_back(v);
  }
  Variant tolerant;
  tolerant.name = "lbp t=2";
  tolerant.options = base;
  tolerant.options.gradient.op = GradientOperator::kLbp;
  tolerant.options.gradient.lbp_tolerance = 2;
  variants.push_back(tolerant);
  Variant small_radius;
  small_radius.name = "lbp R=1";
  small_radius.options = base;
  small_radius.options.gradient.op = GradientOperator::kLbp;
  small_radius.options.gradient.lbp_radius = 1.0;
  variants.push_back(small_radius);

  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  std::printf("# %s\n", command.c_str());
  std::printf(
      "# ROIs: body box + %.2f m along, %.2f m across; q = %.3f, closing %d px, inset %.1f px\n",
      ro.extend_along_m, ro.extend_across_m, base.foreground_quantile, base.closing_size_px,
      base.box_inset_px);
  std::printf("%-8s %-8s %5s %8s %8s %10s %8s %10s %10s\n", "preset", "operator", "rois", "rec@0.1",
              "rec@0.5", "mean IoU", "false/ROI", "ms/ROI", "px/ROI");
  for (const std::string& preset : SplitFields(presets)) {
    SimulationOptions so;
    so.preset = preset;
    so.frames = frames;
    so.seed = seed;
    Simulator simulator(so);
    SimulatedFrame frame;
    std::vector<testing::SimulatedRoi> rois;
    ro.gsd_m_per_px = so.gsd_m_per_px;
    while (simulator.Next(&frame)) {
      if (frame.index % every == 0) testing::MakeSimulatedRois(ro, frame, &rois);
    }
    double pixels = 0;
    for (const auto& r : rois) pixels += static_cast<double>(r.patch.image.total());
    {
      // Reference: the whole ROI as the detection. It shows what IoU the ROI
      // shape alone gives (a segmenter must beat it at IoU >= 0.5).
      int hits_01 = 0, hits_05 = 0;
      double iou_sum = 0;
      for (const auto& r : rois) {
        const double iou =
            IoU(Box{0, 0, double(r.patch.image.cols), double(r.patch.image.rows)}, r.truth);
        hits_01 += iou >= 0.1;
        hits_05 += iou >= 0.5;
        iou_sum += iou;
      }
      const double n = std::max<size_t>(1, rois.size());
      std::printf("%-8s %-8s %5zu %8.3f %8.3f %10.3f %8s %10s %10.0f\n", preset.c_str(), "ROI box",
                  rois.size(), hits_01 / n, hits_05 / n, iou_sum / n, "-", "-", pixels / n);
    }
    for (const Variant& v : variants) {
      const Scores s = Evaluate(v, rois);
      const double n = std::max(1, s.vehicles);
      std::printf("%-8s %-8s %5d %8.3f %8.3f %10.3f %8.3f %10.4f %10.0f\n", preset.c_str(),
                  v.name.c_str(), s.vehicles, s.hits_01 / n, s.hits_05 / n, s.iou_sum / n,
                  s.false_blobs / n, s.ms_per_roi, pixels / std::max<size_t>(1, rois.size()));
    }
  }
  return 0;
}

}  // namespace
}  // namespace aerostack

int main(int argc, char** argv) {
  return aerostack::RunReportingErrors(aerostack::Main, argc, argv);
}
