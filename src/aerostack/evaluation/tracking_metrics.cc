#include "aerostack/evaluation/tracking_metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <unordered_map>

#include <fmt/core.h>

#include "aerostack/util/error.h"
#include "aerostack/util/hungarian.h"

namespace aerostack {

namespace {

constexpr int kAlphas = 19;

// One evaluated frame after do-not-care handling: dense gt and track
// indices, boxes and their IoU matrix (gt-major).
struct TrackFrame {
  std::vector<int> gt, pr;
  std::vector<Box> gt_box, pr_box;
  std::vector<double> iou;
  double Iou(size_t g, size_t p) const { return iou[g * pr.size() + p]; }
};

double Ratio(double num, double den) { return den > 0 ? num / den : 0.0; }

uint64_t PairKey(int g, int p) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(g)) << 32) | static_cast<uint32_t>(p);
}

}  // namespace

std::vector<double> HotaAlphas() {
  std::vector<double> a;
  for (int i = 1; i <= kAlphas; ++i) a.push_back(0.05 * i);
  return a;
}

void CheckTrackingGroundTruth(const GroundTruth& gt, const std::string& path) {
  std::map<std::pair<int, int>, int> seen;  // (frame, id) -> line
  for (const GtObject& o : gt.objects) {
    if (!o.has_id || (o.id < 0 && o.consider)) {
      throw Error(fmt::format(
          "{}:{}: ground-truth box without an object id; tracking metrics need MOT gt "
          "'frame,id,x,y,w,h,...' with an id per vehicle",
          path, o.line));
    }
    if (o.id < 0) continue;  // do-not-care region without identity
    const auto [it, inserted] = seen.emplace(std::make_pair(o.frame, o.id), o.line);
    if (!inserted) {
      throw Error(fmt::format("{}:{}: id {} appears twice in frame {} (also on line {})", path,
                              o.line, o.id, o.frame, it->second));
    }
  }
}

TrackingResult EvaluateTracking(const EvaluationOptions& options, const GroundTruth& gt,
                                const std::vector<FrameDetections>& detections,
                                const std::string& det_name) {
  options.Check();
  const double thr = options.iou_threshold;
  TrackingResult r;
  const std::map<int, std::vector<GtObject>> gt_by_frame = gt.ByFrame();
  if (gt_by_frame.empty()) return r;
  const int first = std::max(gt_by_frame.begin()->first, options.first_frame);
  const int last = options.last_frame >= 0 ? std::min(gt_by_frame.rbegin()->first, options.last_frame)
                                           : gt_by_frame.rbegin()->first;
  std::map<int, std::vector<const Detection*>> det_by_frame;
  for (const FrameDetections& fd : detections) {
    if (fd.frame < first || fd.frame > last) continue;
    for (const Detection& d : fd.detections) det_by_frame[fd.frame].push_back(&d);
  }

  // Dense ids, do-not-care handling, IoU matrices.
  std::map<int, int> gt_index, pr_index;
  std::vector<TrackFrame> frames;
  const std::vector<GtObject> no_gt;
  for (int f = first; f <= last; ++f) {
    const auto g = gt_by_frame.find(f);
    const std::vector<GtObject>& objects = g == gt_by_frame.end() ? no_gt : g->second;
    std::vector<const Detection*> tracked;
    std::map<int, int> ids_here;
    if (auto d = det_by_frame.find(f); d != det_by_frame.end()) {
      for (const Detection* det : d->second) {
        if (det->id < 0) {
          ++r.untracked;
          continue;
        }
        if (!ids_here.emplace(det->id, 0).second) {
          throw Error(fmt::format("{}: frame {}: track id {} appears twice", det_name, f, det->id));
        }
        tracked.push_back(det);
      }
    }
    std::vector<Box> boxes;
    for (const Detection* d : tracked) boxes.push_back(d->box);
    const FrameMatch match = MatchFrame(options, f, objects, boxes);
    std::vector<char> excused(boxes.size(), 0);
    for (int e : match.excused) excused[e] = 1;
    TrackFrame tf;
    for (const GtObject& o : objects) {
      if (!o.consider) continue;
      tf.gt.push_back(gt_index.emplace(o.id, static_cast<int>(gt_index.size())).first->second);
      tf.gt_box.push_back(o.box);
    }
    for (size_t i = 0; i < tracked.size(); ++i) {
      if (excused[i]) {
        ++r.excused;
        continue;
      }
      tf.pr.push_back(
          pr_index.emplace(tracked[i]->id, static_cast<int>(pr_index.size())).first->second);
      tf.pr_box.push_back(tracked[i]->box);
    }
    tf.iou.resize(tf.gt.size() * tf.pr.size());
    for (size_t a = 0; a < tf.gt.size(); ++a)
      for (size_t b = 0; b < tf.pr.size(); ++b) tf.iou[a * tf.pr.size() + b] = IoU(tf.gt_box[a], tf.pr_box[b]);
    r.gt_boxes += static_cast<long long>(tf.gt.size());
    r.detections += static_cast<long long>(tf.pr.size());
    frames.push_back(std::move(tf));
  }
  r.frames = static_cast<long long>(frames.size());
  const int G = static_cast<int>(gt_index.size()), P = static_cast<int>(pr_index.size());
  r.gt_tracks = G;
  r.predicted_tracks = P;
  std::vector<int> gt_count(G, 0), pr_count(P, 0);
  for (const TrackFrame& tf : frames) {
    for (int g : tf.gt) ++gt_count[g];
    for (int p : tf.pr) ++pr_count[p];
  }

  // CLEAR MOT.
  {
    std::vector<int> last_match(G, -1), prev_frame(G, -1), matched_frames(G, 0);
    std::vector<char> ever(G, 0), gap(G, 0);
    double iou_sum = 0;
    for (const TrackFrame& tf : frames) {
      const size_t ng = tf.gt.size(), np = tf.pr.size();
      std::vector<int> pr_of(ng, -1);
      std::vector<char> used(np, 0);
      for (size_t a = 0; a < ng; ++a) {
        const int keep = prev_frame[tf.gt[a]];
        if (keep < 0) continue;
        for (size_t b = 0; b < np; ++b) {
          if (tf.pr[b] == keep && !used[b] && tf.Iou(a, b) >= thr) {
            pr_of[a] = static_cast<int>(b);
            used[b] = 1;
          }
        }
      }
      std::vector<double> w(ng * np, 0.0);
      std::vector<char> allowed(ng * np, 0);
      for (size_t a = 0; a < ng; ++a) {
        for (size_t b = 0; b < np; ++b) {
          const double iou = tf.Iou(a, b);
          w[a * np + b] = iou;
          allowed[a * np + b] = pr_of[a] < 0 && !used[b] && iou >= thr && iou > 0;
        }
      }
      for (const AssignmentPair& m :
           MaxWeightAssignment(w, allowed, static_cast<int>(ng), static_cast<int>(np))) {
        pr_of[m.row] = m.col;
      }
      for (int g : tf.gt) prev_frame[g] = -1;
      for (size_t a = 0; a < ng; ++a) {
        const int g = tf.gt[a];
        if (pr_of[a] < 0) {
          ++r.fn;
          if (ever[g]) gap[g] = 1;
          continue;
        }
        const int p = tf.pr[pr_of[a]];
        ++r.tp;
        iou_sum += tf.Iou(a, pr_of[a]);
        if (last_match[g] >= 0 && last_match[g] != p) ++r.id_switches;
        last_match[g] = p;
        prev_frame[g] = p;
        ++matched_frames[g];
        if (gap[g]) ++r.fragmentations;
        gap[g] = 0;
        ever[g] = 1;
      }
      // Objects absent from this frame lose their previous-frame mapping.
      std::vector<int> still(G, -1);
      for (size_t a = 0; a < ng; ++a) still[tf.gt[a]] = prev_frame[tf.gt[a]];
      prev_frame = std::move(still);
    }
    r.fp = r.detections - r.tp;
    r.mota = 1.0 - static_cast<double>(r.fn + r.fp + r.id_switches) /
                       static_cast<double>(std::max<long long>(r.gt_boxes, 1));
    r.motp = Ratio(iou_sum, static_cast<double>(r.tp));
    for (int g = 0; g < G; ++g) {
      const double ratio = Ratio(matched_frames[g], gt_count[g]);
      if (ratio >= 0.8) {
        ++r.mostly_tracked;
      } else if (ratio < 0.2) {
        ++r.mostly_lost;
      } else {
        ++r.partially_tracked;
      }
    }
  }

  // Identity metrics.
  {
    std::unordered_map<uint64_t, int> together;
    for (const TrackFrame& tf : frames) {
      for (size_t a = 0; a < tf.gt.size(); ++a)
        for (size_t b = 0; b < tf.pr.size(); ++b)
          if (tf.Iou(a, b) >= thr && tf.Iou(a, b) > 0) ++together[PairKey(tf.gt[a], tf.pr[b])];
    }
    std::vector<double> w(static_cast<size_t>(G) * P, 0.0);
    std::vector<char> allowed(static_cast<size_t>(G) * P, 0);
    for (const auto& [key, n] : together) {
      const size_t k = static_cast<size_t>(key >> 32) * P + static_cast<uint32_t>(key);
      w[k] = n;
      allowed[k] = 1;
    }
    r.idtp = std::llround(AssignmentWeight(w, P, MaxWeightAssignment(w, allowed, G, P)));
    r.idfn = r.gt_boxes - r.idtp;
    r.idfp = r.detections - r.idtp;
    r.idp = Ratio(r.idtp, r.idtp + r.idfp);
    r.idr = Ratio(r.idtp, r.idtp + r.idfn);
    r.idf1 = Ratio(2.0 * r.idtp, 2.0 * r.idtp + r.idfp + r.idfn);
  }

  // HOTA.
  {
    const std::vector<double> alphas = HotaAlphas();
    std::unordered_map<uint64_t, std::array<int, kAlphas>> potential, matches;
    for (const TrackFrame& tf : frames) {
      for (size_t a = 0; a < tf.gt.size(); ++a) {
        for (size_t b = 0; b < tf.pr.size(); ++b) {
          const double iou = tf.Iou(a, b);
          if (iou <= 0) continue;
          auto& counts = potential.try_emplace(PairKey(tf.gt[a], tf.pr[b])).first->second;
          for (int k = 0; k < kAlphas; ++k)
            if (iou >= alphas[k] - 1e-12) ++counts[k];
        }
      }
    }
    const auto association = [&](uint64_t key, int n) {
      const int g = static_cast<int>(key >> 32), p = static_cast<int>(static_cast<uint32_t>(key));
      return static_cast<double>(n) / (gt_count[g] + pr_count[p] - n);
    };
    std::array<long long, kAlphas> tp{};
    std::array<double, kAlphas> loc{};
    for (const TrackFrame& tf : frames) {
      const size_t ng = tf.gt.size(), np = tf.pr.size();
      if (ng == 0 || np == 0) continue;
      const double big = 2.0 * (std::min(ng, np) + 1);
      const double eps = 1e-6;
      std::vector<double> w(ng * np);
      std::vector<char> allowed(ng * np);
      for (int k = 0; k < kAlphas; ++k) {
        for (size_t a = 0; a < ng; ++a) {
          for (size_t b = 0; b < np; ++b) {
            const double iou = tf.Iou(a, b);
            const size_t i = a * np + b;
            allowed[i] = iou > 0 && iou >= alphas[k] - 1e-12;
            if (!allowed[i]) {
              w[i] = 0;
              continue;
            }
            const uint64_t key = PairKey(tf.gt[a], tf.pr[b]);
            w[i] = big + association(key, potential.at(key)[k]) + eps * iou;
          }
        }
        for (const AssignmentPair& m :
             MaxWeightAssignment(w, allowed, static_cast<int>(ng), static_cast<int>(np))) {
          ++tp[k];
          loc[k] += tf.Iou(m.row, m.col);
          ++matches.try_emplace(PairKey(tf.gt[m.row], tf.pr[m.col])).first->second[k];
        }
      }
    }
    std::array<double, kAlphas> ass_sum{};
    for (const auto& [key, counts] : matches) {
      for (int k = 0; k < kAlphas; ++k)
        if (counts[k] > 0) ass_sum[k] += counts[k] * association(key, counts[k]);
    }
    for (int k = 0; k < kAlphas; ++k) {
      const double det_a = Ratio(tp[k], static_cast<double>(r.gt_boxes + r.detections - tp[k]));
      const double ass_a = Ratio(ass_sum[k], tp[k]);
      r.deta_alpha.push_back(det_a);
      r.assa_alpha.push_back(ass_a);
      r.hota_alpha.push_back(std::sqrt(det_a * ass_a));
      r.hota += r.hota_alpha.back() / kAlphas;
      r.deta += det_a / kAlphas;
      r.assa += ass_a / kAlphas;
      r.loca += Ratio(loc[k], tp[k]) / kAlphas;
    }
  }
  return r;
}

std::string FormatTrackingTable(
    const std::vector<std::pair<std::string, TrackingResult>>& columns) {
  std::string out = fmt::format("{:<16}", "tracking");
  for (const auto& [name, r] : columns) out += fmt::format(" {:>12}", name.substr(0, 12));
  out += "\n";
  const auto row = [&](const char* label, auto value) {
    out += fmt::format("{:<16}", label);
    for (const auto& [name, r] : columns) out += fmt::format(" {:>12}", value(r));
    out += "\n";
  };
  const auto num = [](double v) { return fmt::format("{:.4f}", v); };
  row("MOTA", [&](const TrackingResult& r) { return num(r.mota); });
  row("MOTP (IoU)", [&](const TrackingResult& r) { return num(r.motp); });
  row("IDF1", [&](const TrackingResult& r) { return num(r.idf1); });
  row("IDP", [&](const TrackingResult& r) { return num(r.idp); });
  row("IDR", [&](const TrackingResult& r) { return num(r.idr); });
  row("HOTA", [&](const TrackingResult& r) { return num(r.hota); });
  row("DetA", [&](const TrackingResult& r) { return num(r.deta); });
  row("AssA", [&](const TrackingResult& r) { return num(r.assa); });
  row("LocA", [&](const TrackingResult& r) { return num(r.loca); });
  row("ID switches", [](const TrackingResult& r) { return std::to_string(r.id_switches); });
  row("IDSW/100 gt trk", [](const TrackingResult& r) {
    return fmt::format("{:.2f}", r.gt_tracks > 0 ? 100.0 * r.id_switches / r.gt_tracks : 0.0);
  });
  row("fragmentations", [](const TrackingResult& r) { return std::to_string(r.fragmentations); });
  row("MT / PT / ML", [](const TrackingResult& r) {
    return fmt::format("{}/{}/{}", r.mostly_tracked, r.partially_tracked, r.mostly_lost);
  });
  row("gt / pred trks", [](const TrackingResult& r) {
    return fmt::format("{}/{}", r.gt_tracks, r.predicted_tracks);
  });
  row("untracked dets", [](const TrackingResult& r) { return std::to_string(r.untracked); });
  return out;
}

}  // namespace aerostack
