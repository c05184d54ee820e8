// Scoring speed of the evaluation stage (Hungarian matching per frame).
// Synthetic sequence: `objects` 10x20 boxes per frame on a grid, detections =
// the boxes jittered by up to +-3 px plus `objects`/10 random false
// positives, with a fixed seed. Prints the metrics and the time per frame.
//   evaluation_bench [--frames 2000] [--objects 20] [--seed 1]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <random>

#include "aerostack/util/hungarian.h"
#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/util/timer.h"

int main(int argc, char** argv) {
  using namespace aerostack;
  int frames = 2000, objects = 20, seed = 1;
  CLI::App app{"evaluation benchmark"};
  app.add_option("--frames", frames, "frames")->capture_default_str();
  app.add_option("--objects", objects, "GT objects per frame")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-3.0, 3.0), pos(0.0, 1000.0);
  GroundTruth gt;
  std::vector<FrameDetections> det;
  for (int f = 0; f < frames; ++f) {
    FrameDetections fd{f, {}};
    for (int i = 0; i < objects; ++i) {
      const Box b{40.0 * (i % 10) + 0.5 * f, 60.0 * (i / 10.0), 10, 20};
      gt.objects.push_back({.frame = f, .id = i, .box = b});
      Detection d;
      d.box = {b.x + jitter(rng), b.y + jitter(rng), b.w + jitter(rng) / 3, b.h + jitter(rng) / 3};
      fd.detections.push_back(d);
    }
    for (int i = 0; i < objects / 10; ++i) {
      Detection d;
      d.box = {pos(rng), pos(rng) + 2000, 10, 20};
      fd.detections.push_back(d);
    }
    det.push_back(std::move(fd));
  }
  Stopwatch watch;
  const SequenceEvaluation e = EvaluateSequence({}, gt, det);
  const double ms = watch.ElapsedMs();
  std::printf("evaluation_bench --frames %d --objects %d --seed %d\n", frames, objects, seed);
  std::printf("  tp %lld fp %lld fn %lld  f-score %.4f  N-MODA %.4f  N-MODP %.4f\n", e.result.tp,
              e.result.fp, e.result.fn, e.result.f_score, e.result.n_moda, e.result.n_modp);
  std::printf("  EvaluateSequence: %.1f ms total, %.3f ms/frame (%d GT x %d det per frame)\n", ms,
              ms / frames, objects, objects + objects / 10);

  // Dense Hungarian on random n x n IoU-like matrices.
  for (int n : {10, 30, 100}) {
    std::vector<double> w(static_cast<size_t>(n) * n);
    std::vector<char> allowed(w.size(), 1);
    std::uniform_real_distribution<double> unit(0.1, 1.0);
    for (auto& v : w) v = unit(rng);
    const int reps = n <= 30 ? 200 : 10;
    Stopwatch hw;
    size_t matched = 0;
    for (int r = 0; r < reps; ++r) matched += MaxWeightAssignment(w, allowed, n, n).size();
    std::printf("  MaxWeightAssignment %dx%d dense: %.3f ms (matched %zu)\n", n, n,
                hw.ElapsedMs() / reps, matched / reps);
  }
  return 0;
}
