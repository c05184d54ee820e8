// Training of the vehicle detector (paper Sec. 3.3; METHOD.md item 5):
// sample extraction, Real AdaBoost with hard-negative mining rounds, and a
// held-out evaluation (ROC AUC, precision/recall at the chosen threshold,
// and detection precision/recall on whole held-out images).
//
// Sources of labelled vehicles:
//  (a) the real top-view drone images (`drone_dir`: images/NAME.jpg with YOLO
//      labels labels/NAME.txt, "class cx cy w h" normalised);
//  (b) any video with MOT ground truth (`gt_video` + `gt`);
//  (c) the simulator (`simulate` = a preset name): vehicles with their exact
//      heading and body outline (simulation/simulator.h).
// Each image is first rescaled by the GSD ratio (source GSD / sample GSD,
// INTER_AREA) so that everything below works at the sample GSD (0.3 m/px).
// Axis-aligned labels do not say which way a vehicle points: its long axis
// gives the orientation up to 180 degrees (boxes closer to square than
// `min_aspect` are skipped, as are boxes touching the image border). Each
// vehicle is rotated upright (long axis vertical) and cropped to the window
// with `context_pad_px` of extra context for the channel computation; the
// 180-degree rotation and both mirror images are added (4 samples per
// vehicle). A vehicle whose length plus `context_margin` at both ends does not
// fit the window is scaled down to fit (the detector's coarser scales find it).
// Negatives: random positions and orientations whose object box overlaps no
// labelled box (IoU < 0.1); then `hard_negative_rounds` rounds that scan the
// training images (4 rotations by 90 degrees, all scales) with the current
// model and add the best-scoring windows that overlap no label (IoU < 0.3),
// retraining from scratch each round (Dollar's acfTrain bootstrapping).
//
// The held-out split is by image (a seeded shuffle of the sorted names) so no
// vehicle of a held-out image is seen in training, or by sequence
// (`holdout_by_sequence`). Everything is seeded and
// the parallel parts write per-image results that are concatenated in order,
// so the same command gives the same model bytes.
#pragma once

#include <string>
#include <vector>

#include "aerostack/detection/adaboost.h"
#include "aerostack/detection/channel_features.h"
#include "aerostack/detection/detector_model.h"
#include "aerostack/detection/training_augmentation.h"

namespace aerostack {

class OptionSet;

struct DetectorTrainingOptions {
  static constexpr const char* kSection = "train_detector";
  std::string drone_dir;  // (a); empty = not used
  std::string gt_video;   // (b); empty = not used
  std::string gt;         // MOT ground truth of gt_video
  // (c): simulator preset; empty = not used. Frames simulated, the step
  // between used frames, and the simulator's seed.
  std::string simulate;
  int simulate_frames = 200;
  int simulate_frame_step = 10;
  int simulate_seed = 1;
  // Simulated vehicles less visible than this (visible / body pixels) are
  // not used as positives (they still keep negatives away).
  double simulate_min_visibility = 0.9;
  // GSD of the drone images (~100 px per ~4.5 m car, data README) and of the
  // ground-truth video, m/px.
  double drone_gsd_m_per_px = 0.05;
  double video_gsd_m_per_px = 0.3;
  // GSD of the samples = the model's GSD (paper: ~0.3 m/px).
  double sample_gsd_m_per_px = 0.3;
  // Window (paper: 16x32 samples), px at the sample GSD.
  int window_width = 16;
  int window_height = 32;
  // Extra context around each crop for the channel computation, px (covers
  // the convTri supports so crops see what a whole-patch scan sees).
  int context_pad_px = 8;
  // Minimum margin beyond each end of the vehicle inside the window, as a
  // fraction of the vehicle length [GUESS]; longer vehicles are scaled down.
  double context_margin = 0.2;
  // Boxes with long/short side ratio below this have an ambiguous orientation.
  double min_aspect = 1.4;
  // Size augmentation: each positive variant is scaled by a factor drawn
  // log-uniformly from [1 / (1 + j), 1 + j], so that the model also scores
  // vehicles somewhat smaller or larger than the training set's mean at its
  // GSD (a wrong GSD estimate, small and large cars). 0 = off (the shipped
  // model).
  double scale_jitter = 0.0;
  // Off-scale negatives: each vehicle also gives two negatives, its crop
  // scaled by 1 / f (too small for the window) and by f (too large), so the
  // model answers to one vehicle size in metres: the GSD estimate
  // (pipeline/gsd_estimate.h) uses it as a scale probe, and the detector's
  // scales 1, 0.7, 0.5 cover the sizes between. 0 = off.
  double off_scale_factor = 0.0;
  // Degraded copies of the training images (training_augmentation.h),
  // options train_detector.augment_*.
  AppearanceAugmentationOptions augment;
  // Random background samples per image.
  int negatives_per_image = 40;
  // Hard-negative mining rounds, the most windows kept per image per round,
  // and the trees of the intermediate models (final model: boost.num_weak).
  int hard_negative_rounds = 2;
  int hard_negatives_per_image = 12;
  int mining_num_weak = 64;
  // Fraction of images held out for evaluation and the seed of every random choice.
  double holdout_fraction = 0.2;
  // Hold out whole drone sequences instead of single images: the images of a
  // sequence are frames of one flight, so neighbours look alike and an image
  // split measures less generalisation than a sequence split.
  bool holdout_by_sequence = false;
  int seed = 1;
  // Score threshold stored in the model and used for the reported precision/recall.
  double threshold = 0.0;
  // Evaluate this model file on all images of the sources instead of
  // training (e.g. the drone model on simulated frames); empty = train.
  std::string evaluate_model;
  // Use at most this many images of each source (0 = all); for quick tests.
  int max_images = 0;
  // Every n-th frame of gt_video is used.
  int video_frame_step = 10;
  void DescribeFields(OptionSet* set);
  void Check() const;
};

struct DetectorTrainingReport {
  int train_images = 0, holdout_images = 0;
  int train_positives = 0, train_negatives = 0, hard_negatives = 0;
  int holdout_positives = 0, holdout_negatives = 0;
  double holdout_auc = 0;
  double holdout_precision = 0, holdout_recall = 0;  // windows, at the threshold
  // Sliding-window detection on the held-out images (IoU >= 0.1, one-to-one).
  int detection_tp = 0, detection_fp = 0, detection_fn = 0;
  double detection_precision = 0, detection_recall = 0;
  double seconds = 0;
  std::vector<std::string> log;  // one line per step, for the CLI
};

// Trains the model. Throws aerostack::Error for unreadable inputs or when a
// source yields no positive samples.
DetectorModel TrainDetector(const DetectorTrainingOptions& options, const BoostOptions& boost,
                            const ChannelOptions& channels, DetectorTrainingReport* report);

// Area under the ROC curve (Mann-Whitney; ties count 1/2). labels are +1/-1.
double RocAuc(const std::vector<double>& scores, const std::vector<int>& labels);

// The upright crop (window plus `pad` px on each side) of a vehicle whose
// long axis is along `direction_rad` (image coordinates, y down) and whose
// centre is `center`, scaled by `scale` (crop px per image px); `mirror`
// flips it left-right. Outside the image: 127.
void ExtractUprightCrop(const cv::Mat& grey, cv::Point2d center, double direction_rad, double scale,
                        bool mirror, int window_w, int window_h, int pad, cv::Mat* crop);

}  // namespace aerostack
