// `aerostack train-detector --drone-dir DIR --out MODEL [--gt-video VIDEO --gt GT]
//                           [--simulate PRESET]`
// trains the ICF + Real AdaBoost vehicle detector (detection/detector_training.h)
// and prints the held-out evaluation: ROC AUC, window precision/recall at the
// threshold, and detection precision/recall on the held-out images.
// With --evaluate MODEL it trains nothing and evaluates MODEL on all images of
// the given sources (e.g. the drone model on simulated frames).
// Every option of the sections train_detector, boost and detector_channels can
// be set with --set section.key=value (see `aerostack config --defaults`).
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "aerostack/cli/command_registry.h"
#include "aerostack/detection/detector_training.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack::cli {
namespace {

struct TrainState {
  DetectorTrainingOptions training;
  BoostOptions boost;
  ChannelOptions channels;
  std::string out;
  std::vector<std::string> sets;
};

void ApplySet(const std::string& assignment, TrainState* s) {
  const size_t eq = assignment.find('=');
  const size_t dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq) {
    throw Error("--set " + assignment + ": expected section.key=value");
  }
  const std::string section = assignment.substr(0, dot);
  const std::string key = assignment.substr(dot + 1, eq - dot - 1);
  const std::string value = assignment.substr(eq + 1);
  auto apply = [&](auto* options) {
    OptionSet set(options->kSection);
    options->DescribeFields(&set);
    if (set.Find(key) == nullptr) throw Error("--set " + assignment + ": unknown key " + key);
    set.SetFromText(key, value);
  };
  if (section == DetectorTrainingOptions::kSection) {
    apply(&s->training);
  } else if (section == BoostOptions::kSection) {
    apply(&s->boost);
  } else if (section == ChannelOptions::kSection) {
    apply(&s->channels);
  } else {
    throw Error("--set " + assignment +
                ": section must be train_detector, boost or "
                "detector_channels");
  }
}

int Run(TrainState* s) {
  for (const std::string& a : s->sets) ApplySet(a, s);
  const bool evaluate_only = !s->training.evaluate_model.empty();
  if (!evaluate_only) {
    if (s->out.empty()) throw Error("train-detector: --out MODEL is required");
    CheckWritableOutputPath(s->out);
  }
  DetectorTrainingReport report;
  const DetectorModel model = TrainDetector(s->training, s->boost, s->channels, &report);
  if (!evaluate_only) SaveDetectorModel(model, s->out);
  for (const std::string& line : report.log) std::printf("%s\n", line.c_str());
  std::printf("held-out: %d images, %d positive windows (2 per vehicle), %d background windows\n",
              report.holdout_images, report.holdout_positives, report.holdout_negatives);
  std::printf("held-out ROC AUC: %.4f\n", report.holdout_auc);
  std::printf("held-out windows at threshold %g: precision %.4f recall %.4f\n", model.threshold,
              report.holdout_precision, report.holdout_recall);
  std::printf(
      "held-out detection (sliding window + NMS, IoU >= 0.1): precision %.4f recall %.4f "
      "(tp %d fp %d fn %d)\n",
      report.detection_precision, report.detection_recall, report.detection_tp, report.detection_fp,
      report.detection_fn);
  if (evaluate_only) {
    std::printf("evaluated %d trees in %.1f s\n", model.trees.num_trees(), report.seconds);
  } else {
    std::printf("trained %d trees in %.1f s; wrote %s\n", model.trees.num_trees(), report.seconds,
                s->out.c_str());
  }
  return 0;
}

CommandRun SetUp(CLI::App* sub) {
  auto s = std::make_shared<TrainState>();
  sub->add_option("--drone-dir", s->training.drone_dir,
                  "folder with images/ and YOLO labels/ of top-view vehicles");
  sub->add_option("--gt-video", s->training.gt_video, "video with MOT ground truth");
  sub->add_option("--gt", s->training.gt, "MOT ground truth of --gt-video");
  sub->add_option("--simulate", s->training.simulate, "simulator preset as source (c)");
  sub->add_option("--out", s->out, "model file to write (not with --evaluate)");
  sub->add_option("--evaluate", s->training.evaluate_model,
                  "evaluate this model on all images of the sources instead of training");
  sub->add_option("--num-weak", s->boost.num_weak, "number of trees");
  sub->add_option("--rounds", s->training.hard_negative_rounds, "hard-negative mining rounds");
  sub->add_option("--seed", s->training.seed, "seed of the split and the random negatives");
  sub->add_option("--max-images", s->training.max_images, "at most this many images per source");
  sub->add_option("--threshold", s->training.threshold, "score threshold stored in the model");
  sub->add_option("--set", s->sets,
                  "section.key=value for train_detector, boost, "
                  "detector_channels options");
  return [s] { return Run(s.get()); };
}

const CommandRegistrar kRegistrar{"train-detector",
                                  "Train the vehicle detector (ICF + Real AdaBoost)", SetUp};

}  // namespace
}  // namespace aerostack::cli
