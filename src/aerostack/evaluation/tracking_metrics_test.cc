#include "aerostack/evaluation/tracking_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "aerostack/util/error.h"

namespace aerostack {
namespace {

constexpr double kTol = 1e-9;

struct Seq {
  GroundTruth gt;
  std::map<int, std::vector<Detection>> det;
  void Gt(int frame, int id, Box b, bool consider = true) {
    GtObject o;
    o.frame = frame;
    o.id = id;
    o.box = b;
    o.consider = consider;
    gt.objects.push_back(o);
  }
  void Det(int frame, int id, Box b) {
    Detection d;
    d.box = b;
    d.id = id;
    det[frame].push_back(d);
  }
  TrackingResult Eval(double iou = 0.5) const {
    EvaluationOptions o;
    o.iou_threshold = iou;
    std::vector<FrameDetections> fd;
    for (const auto& [f, d] : det) fd.push_back({f, d});
    return EvaluateTracking(o, gt, fd, "test.csv");
  }
};

const Box kA{0, 0, 10, 10};

// One object, tracked by id 7 then id 8: one switch; each identity holds
// half the object (IDF1 0.5, AssA 0.5, HOTA sqrt(0.5)).
TEST(TrackingMetrics, HandComputedIdSwitch) {
  Seq s;
  for (int f = 0; f < 4; ++f) {
    s.Gt(f, 1, kA);
    s.Det(f, f < 2 ? 7 : 8, kA);
  }
  const TrackingResult r = s.Eval();
  EXPECT_EQ(r.tp, 4);
  EXPECT_EQ(r.fp, 0);
  EXPECT_EQ(r.fn, 0);
  EXPECT_EQ(r.id_switches, 1);
  EXPECT_EQ(r.fragmentations, 0);
  EXPECT_NEAR(r.mota, 0.75, kTol);
  EXPECT_NEAR(r.motp, 1.0, kTol);
  EXPECT_EQ(r.idtp, 2);
  EXPECT_NEAR(r.idf1, 0.5, kTol);
  EXPECT_NEAR(r.idp, 0.5, kTol);
  EXPECT_NEAR(r.idr, 0.5, kTol);
  EXPECT_NEAR(r.deta, 1.0, kTol);
  EXPECT_NEAR(r.assa, 0.5, kTol);
  EXPECT_NEAR(r.hota, std::sqrt(0.5), kTol);
  EXPECT_EQ(r.mostly_tracked, 1);
  EXPECT_EQ(r.gt_tracks, 1);
  EXPECT_EQ(r.predicted_tracks, 2);
}

// One object of 5 frames, missed on frame 2: one fragmentation, one miss.
TEST(TrackingMetrics, HandComputedFragmentation) {
  Seq s;
  for (int f = 0; f < 5; ++f) {
    s.Gt(f, 1, kA);
    if (f != 2) s.Det(f, 3, kA);
  }
  const TrackingResult r = s.Eval();
  EXPECT_EQ(r.fn, 1);
  EXPECT_EQ(r.id_switches, 0);
  EXPECT_EQ(r.fragmentations, 1);
  EXPECT_NEAR(r.mota, 0.8, kTol);
  EXPECT_EQ(r.mostly_tracked, 1);  // 4/5 = 80 %
  EXPECT_NEAR(r.idf1, 8.0 / 9.0, kTol);
  EXPECT_NEAR(r.deta, 0.8, kTol);
  EXPECT_NEAR(r.assa, 0.8, kTol);
  EXPECT_NEAR(r.hota, 0.8, kTol);
}

// IoU 1/3: a match for the 6 alphas 0.05 .. 0.30, none above.
TEST(TrackingMetrics, HotaIntegratesOverAlpha) {
  Seq s;
  s.Gt(0, 1, kA);
  s.Det(0, 1, {5, 0, 10, 10});
  const TrackingResult r = s.Eval(0.3);
  ASSERT_EQ(r.hota_alpha.size(), 19u);
  for (int k = 0; k < 19; ++k) EXPECT_NEAR(r.hota_alpha[k], k < 6 ? 1.0 : 0.0, kTol) << k;
  EXPECT_NEAR(r.hota, 6.0 / 19.0, kTol);
  EXPECT_NEAR(r.loca, 6.0 / 19.0 / 3.0, kTol);
  EXPECT_NEAR(r.motp, 1.0 / 3.0, kTol);
}

// CLEAR keeps the previous frame's correspondence while it is valid, even
// when another track overlaps more; the other is a false positive.
TEST(TrackingMetrics, ClearKeepsValidCorrespondences) {
  Seq s;
  s.Gt(0, 1, kA);
  s.Det(0, 5, {2, 0, 10, 10});  // IoU 8/12
  s.Gt(1, 1, kA);
  s.Det(1, 5, {2, 0, 10, 10});
  s.Det(1, 6, {0.5, 0, 10, 10});  // IoU 0.905
  const TrackingResult r = s.Eval();
  EXPECT_EQ(r.id_switches, 0);
  EXPECT_EQ(r.tp, 2);
  EXPECT_EQ(r.fp, 1);
  EXPECT_NEAR(r.motp, 8.0 / 12.0, kTol);
}

// A switch counts against the last mapping, across frames without one.
TEST(TrackingMetrics, SwitchAcrossAGap) {
  Seq s;
  for (int f = 0; f < 3; ++f) s.Gt(f, 1, kA);
  s.Det(0, 5, kA);
  s.Det(2, 6, kA);
  const TrackingResult r = s.Eval();
  EXPECT_EQ(r.id_switches, 1);
  EXPECT_EQ(r.fragmentations, 1);
  EXPECT_EQ(r.fn, 1);
  EXPECT_EQ(r.mostly_tracked + r.partially_tracked + r.mostly_lost, 1);
  EXPECT_EQ(r.partially_tracked, 1);  // 2/3
}

// Do-not-care objects: a tracked box on one is excused (no FP); untracked
// boxes (id -1) are left out; a DCO is no object to find.
TEST(TrackingMetrics, DoNotCareAndUntracked) {
  Seq s;
  s.Gt(0, 1, kA);
  s.Gt(0, 2, {50, 50, 10, 10}, false);
  s.Det(0, 4, kA);
  s.Det(0, 9, {50, 50, 10, 10});
  s.Det(0, -1, {100, 100, 10, 10});
  const TrackingResult r = s.Eval();
  EXPECT_EQ(r.excused, 1);
  EXPECT_EQ(r.untracked, 1);
  EXPECT_EQ(r.fp, 0);
  EXPECT_EQ(r.gt_boxes, 1);
  EXPECT_NEAR(r.mota, 1.0, kTol);
  EXPECT_NEAR(r.idf1, 1.0, kTol);
  EXPECT_NEAR(r.hota, 1.0, kTol);
}

TEST(TrackingMetrics, DuplicateTrackIdInAFrameIsAnError) {
  Seq s;
  s.Gt(0, 1, kA);
  s.Det(0, 4, kA);
  s.Det(0, 4, {30, 0, 10, 10});
  try {
    s.Eval();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("test.csv: frame 0: track id 4"), std::string::npos)
        << e.what();
  }
}

TEST(CheckTrackingGroundTruth, NamesFileAndLine) {
  const auto message = [](const std::string& text) {
    try {
      CheckTrackingGroundTruth(ParseGroundTruth(text, "gt.txt"), "gt.txt");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message("0,1,0,0,10,10,1,1,1\n1,1,0,0,10,10,1,1,1\n"), "");
  EXPECT_NE(message("0,1,0,0,10,10\n0,0,10,10,5\n").find("gt.txt:2: ground-truth box without"),
            std::string::npos);
  const std::string dup = message("0,1,0,0,10,10\n# comment\n0,1,20,0,10,10\n");
  EXPECT_NE(dup.find("gt.txt:3: id 1 appears twice in frame 0 (also on line 1)"),
            std::string::npos)
      << dup;
  // Do-not-care regions without identity (id -1) are fine.
  EXPECT_EQ(message("0,-1,0,0,10,10,0,0,1\n0,-1,50,0,10,10,0,0,1\n"), "");
  EXPECT_NE(message("0,-1,0,0,10,10,1,1,1\n").find("gt.txt:1:"), std::string::npos);
}

// Random tiny sequences: boxes on a coarse grid so that IoU takes a few
// distinct values, tracks that swap and drop out.
Seq RandomSeq(std::mt19937* rng, int frames, int n_gt, int n_pr) {
  Seq s;
  std::uniform_int_distribution<int> pos(0, 3), coin(0, 3);
  for (int f = 0; f < frames; ++f) {
    for (int g = 0; g < n_gt; ++g)
      if (coin(*rng) != 0) s.Gt(f, g, {double(10 * pos(*rng)), 0, 10, 10});
    for (int p = 0; p < n_pr; ++p)
      if (coin(*rng) != 0) s.Det(f, 100 + p, {10.0 * pos(*rng) + 2.5 * coin(*rng), 0, 10, 10});
  }
  return s;
}

// Oracle for IDF1: every one-to-one matching of gt ids to track ids,
// enumerated.
TEST(TrackingMetrics, IdTruePositivesMatchEnumeration) {
  std::mt19937 rng(11);
  const double thr = 0.5;
  int checked = 0, nonzero = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Seq s = RandomSeq(&rng, 6, 3, 4);
    std::map<std::pair<int, int>, int> together;
    long long gt_boxes = 0, det_boxes = 0;
    for (const GtObject& o : s.gt.objects) {
      ++gt_boxes;
      auto it = s.det.find(o.frame);
      if (it == s.det.end()) continue;
      for (const Detection& d : it->second)
        if (IoU(o.box, d.box) >= thr) ++together[{o.id, d.id}];
    }
    for (const auto& [f, d] : s.det) {
      // Only frames inside the gt's annotated range are scored.
      if (f <= s.gt.MaxFrame()) det_boxes += static_cast<long long>(d.size());
    }
    std::function<int(int, std::set<int>)> best = [&](int g, std::set<int> used) -> int {
      if (g == 3) return 0;
      int b = best(g + 1, used);
      for (int p = 100; p < 104; ++p) {
        if (used.count(p)) continue;
        auto it = together.find({g, p});
        if (it == together.end()) continue;
        std::set<int> u = used;
        u.insert(p);
        b = std::max(b, it->second + best(g + 1, u));
      }
      return b;
    };
    int first_gt = 1 << 30;
    for (const GtObject& o : s.gt.objects) first_gt = std::min(first_gt, o.frame);
    if (first_gt > 0) continue;  // keep the scored range the whole sequence
    const TrackingResult r = s.Eval(thr);
    ++checked;
    nonzero += r.idtp > 0;
    EXPECT_EQ(r.idtp, best(0, {})) << "trial " << trial;
    EXPECT_EQ(r.gt_boxes, gt_boxes);
    EXPECT_EQ(r.detections, det_boxes);
    EXPECT_NEAR(r.idf1, 2.0 * r.idtp / (gt_boxes + det_boxes), kTol);
  }
  EXPECT_GE(checked, 30);
  EXPECT_GE(nonzero, 20);
}

// Oracle for HOTA: per frame and alpha, every one-to-one matching of pairs
// with IoU >= alpha enumerated, keeping the lexicographic best (matches,
// sum of A_max, sum of IoU); then the paper's DetA, AssA and HOTA.
TEST(TrackingMetrics, HotaMatchesEnumeration) {
  std::mt19937 rng(5);
  int checked = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const Seq s = RandomSeq(&rng, 5, 3, 3);
    int first_gt = 1 << 30;
    for (const GtObject& o : s.gt.objects) first_gt = std::min(first_gt, o.frame);
    if (s.gt.objects.empty() || first_gt > 0) continue;
    const int last = s.gt.MaxFrame();
    std::map<int, int> gt_n, pr_n;
    for (const GtObject& o : s.gt.objects) ++gt_n[o.id];
    for (const auto& [f, ds] : s.det)
      if (f <= last)
        for (const Detection& d : ds) ++pr_n[d.id];
    long long n_gt = 0, n_pr = 0;
    for (auto& [k, v] : gt_n) n_gt += v;
    for (auto& [k, v] : pr_n) n_pr += v;
    double hota = 0;
    for (double alpha : HotaAlphas()) {
      std::map<std::pair<int, int>, int> pm, m;
      for (const GtObject& o : s.gt.objects) {
        auto it = s.det.find(o.frame);
        if (it == s.det.end()) continue;
        for (const Detection& d : it->second) {
          const double iou = IoU(o.box, d.box);
          if (iou > 0 && iou >= alpha - 1e-12) ++pm[{o.id, d.id}];
        }
      }
      const auto amax = [&](int g, int p) {
        const int n = pm[{g, p}];
        return double(n) / (gt_n[g] + pr_n[p] - n);
      };
      long long tp = 0;
      for (int f = 0; f <= last; ++f) {
        std::vector<const GtObject*> gs;
        for (const GtObject& o : s.gt.objects)
          if (o.frame == f) gs.push_back(&o);
        const std::vector<Detection> none;
        auto it = s.det.find(f);
        const std::vector<Detection>& ds = it == s.det.end() ? none : it->second;
        struct Best {
          int n = -1;
          double a = 0, iou = 0;
          std::vector<std::pair<int, int>> pairs;
        } best;
        std::vector<std::pair<int, int>> cur;
        std::function<void(size_t, std::vector<char>, int, double, double)> rec =
            [&](size_t gi, std::vector<char> used, int n, double a, double iou_sum) {
              if (gi == gs.size()) {
                const bool better =
                    n > best.n || (n == best.n && (a > best.a + 1e-12 ||
                                                   (std::abs(a - best.a) <= 1e-12 && iou_sum > best.iou + 1e-12)));
                if (better) best = {n, a, iou_sum, cur};
                return;
              }
              rec(gi + 1, used, n, a, iou_sum);
              for (size_t j = 0; j < ds.size(); ++j) {
                const double iou = IoU(gs[gi]->box, ds[j].box);
                if (used[j] || iou <= 0 || iou < alpha - 1e-12) continue;
                std::vector<char> u = used;
                u[j] = 1;
                cur.push_back({gs[gi]->id, ds[j].id});
                rec(gi + 1, u, n + 1, a + amax(gs[gi]->id, ds[j].id), iou_sum + iou);
                cur.pop_back();
              }
            };
        rec(0, std::vector<char>(ds.size(), 0), 0, 0, 0);
        tp += best.n;
        for (const auto& pr : best.pairs) ++m[pr];
      }
      double ass = 0;
      for (const auto& [pr, n] : m) ass += n * double(n) / (gt_n[pr.first] + pr_n[pr.second] - n);
      const double det_a = tp > 0 ? double(tp) / (n_gt + n_pr - tp) : 0.0;
      const double ass_a = tp > 0 ? ass / tp : 0.0;
      hota += std::sqrt(det_a * ass_a) / 19;
    }
    EXPECT_NEAR(s.Eval().hota, hota, 1e-9) << "trial " << trial;
    checked += hota > 0;
  }
  EXPECT_GE(checked, 18);
}

}  // namespace
}  // namespace aerostack
