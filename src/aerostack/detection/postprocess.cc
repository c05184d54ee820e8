#include "aerostack/detection/postprocess.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {

void PostprocessOptions::DescribeFields(OptionSet* set) {
  set->Add("fuse_iou", &fuse_iou,
           "segmentation: boxes with IoU above this are fused into their mean box",
           Range{0.0, 1.0});
  set->Add("fuse_iou_stacked", &fuse_iou_stacked,
           "segmentation: the same for two boxes that both come from stacks", Range{0.0, 1.0});
  set->Add("nms_iou", &nms_iou, "detector: non-maximum suppression drops boxes with IoU above this",
           Range{0.0, 1.0});
  set->Add("min_motion_vectors", &min_motion_vectors,
           "detections with fewer motion vectors inside are stationary outliers (0 = off)",
           Range{0, 1e6});
  set->Add("min_in_view_fraction", &min_in_view_fraction,
           "detections with less of their box inside the frame are dropped (0 = keep all)",
           Range{0.0, 1.0});
}

void PostprocessOptions::Check() const { CheckFields(*this); }

namespace {

// Indices of `detections` by descending score; ties by larger area, then
// top-left first, then input order, so the result does not depend on the
// order in which parallel ROIs appended their detections (unless exact
// duplicates differ in metadata only).
std::vector<size_t> ScoreOrder(const std::vector<Detection>& detections) {
  std::vector<size_t> order(detections.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const Detection& da = detections[a];
    const Detection& db = detections[b];
    if (da.score != db.score) return da.score > db.score;
    if (da.box.area() != db.box.area()) return da.box.area() > db.box.area();
    if (da.box.y != db.box.y) return da.box.y < db.box.y;
    return da.box.x < db.box.x;
  });
  return order;
}

}  // namespace

void FuseDuplicates(const PostprocessOptions& options, std::vector<Detection>* detections) {
  const std::vector<Detection>& in = *detections;
  const std::vector<size_t> order = ScoreOrder(in);
  std::vector<bool> used(in.size(), false);
  std::vector<Detection> out;
  for (size_t i = 0; i < order.size(); ++i) {
    const size_t seed = order[i];
    if (used[seed]) continue;
    used[seed] = true;
    Detection fused = in[seed];
    Box sum = in[seed].box;
    int members = 1;
    for (size_t j = i + 1; j < order.size(); ++j) {
      const size_t other = order[j];
      const bool stacked = in[seed].source == "stack" && in[other].source == "stack";
      const double threshold = stacked ? options.fuse_iou_stacked : options.fuse_iou;
      if (used[other] || IoU(in[seed].box, in[other].box) <= threshold) continue;
      used[other] = true;
      sum.x += in[other].box.x;
      sum.y += in[other].box.y;
      sum.w += in[other].box.w;
      sum.h += in[other].box.h;
      fused.score = std::max(fused.score, in[other].score);
      ++members;
    }
    fused.box = Box{sum.x / members, sum.y / members, sum.w / members, sum.h / members};
    out.push_back(std::move(fused));
  }
  *detections = std::move(out);
}

void SuppressNonMaxima(const PostprocessOptions& options, std::vector<Detection>* detections) {
  const std::vector<Detection>& in = *detections;
  std::vector<Detection> kept;
  for (size_t index : ScoreOrder(in)) {
    bool suppressed = false;
    for (const Detection& k : kept) {
      if (IoU(k.box, in[index].box) > options.nms_iou) {
        suppressed = true;
        break;
      }
    }
    if (!suppressed) kept.push_back(in[index]);
  }
  *detections = std::move(kept);
}

void RemoveOutliers(const PostprocessOptions& options,
                    const std::vector<cv::Point2d>& motion_vector_positions,
                    std::vector<Detection>* detections) {
  if (options.min_motion_vectors <= 0) return;
  std::erase_if(*detections, [&](const Detection& d) {
    int inside = 0;
    for (const cv::Point2d& p : motion_vector_positions) {
      if (d.box.Contains(p) && ++inside >= options.min_motion_vectors) return false;
    }
    return true;
  });
}

void KeepInView(const PostprocessOptions& options, const Box& frame,
                std::vector<Detection>* detections) {
  std::vector<Detection>& all = *detections;
  size_t kept = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    const Box cut = Intersect(all[i].box, frame);
    if (!(cut.area() > 0) || cut.area() < options.min_in_view_fraction * all[i].box.area()) {
      continue;
    }
    all[i].box = cut;
    if (kept != i) all[kept] = std::move(all[i]);
    ++kept;
  }
  all.resize(kept);
}

void Postprocess(const PostprocessOptions& options, std::string_view method,
                 const std::vector<cv::Point2d>& motion_vector_positions,
                 std::vector<Detection>* detections) {
  if (method == "segmentation") {
    FuseDuplicates(options, detections);
  } else if (method == "detector") {
    SuppressNonMaxima(options, detections);
  } else {
    throw Error("postprocess: unknown detection method \"" + std::string(method) +
                "\" (expected segmentation or detector)");
  }
  RemoveOutliers(options, motion_vector_positions, detections);
}

void ToImageDetections(const SearchPatch& patch, const std::vector<ScoredBox>& boxes,
                       std::string_view method, std::vector<Detection>* detections) {
  for (const ScoredBox& b : boxes) {
    Detection d;
    d.box = MapToImage(patch, b.box);
    d.score = b.score;
    d.method = std::string(method);
    d.source = patch.source;
    d.stack_id = patch.stack_id;
    detections->push_back(std::move(d));
  }
}

}  // namespace aerostack
