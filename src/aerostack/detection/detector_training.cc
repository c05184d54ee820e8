#include "aerostack/detection/detector_training.h"

#include <fmt/core.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "aerostack/detection/vehicle_detector.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"
#include "aerostack/util/timer.h"

namespace aerostack {

namespace fs = std::filesystem;

void DetectorTrainingOptions::DescribeFields(OptionSet* set) {
  set->Add("drone_dir", &drone_dir,
           "folder with images/ and YOLO labels/ of top-view vehicles; empty = not used");
  set->Add("gt_video", &gt_video, "video with MOT ground truth; empty = not used");
  set->Add("gt", &gt, "MOT ground-truth file of gt_video");
  set->Add("simulate", &simulate, "simulator preset for (c); empty = not used");
  set->Add("simulate_frames", &simulate_frames, "frames to simulate", Range{1, 1e6});
  set->Add("simulate_frame_step", &simulate_frame_step, "use every n-th simulated frame",
           Range{1, 1e6});
  set->Add("simulate_seed", &simulate_seed, "simulator seed", Range{0, 1e9});
  set->Add("simulate_min_visibility", &simulate_min_visibility,
           "least visible fraction of a simulated vehicle used as a positive", Range{0.0, 1.0});
  set->Add("drone_gsd_m_per_px", &drone_gsd_m_per_px, "GSD of the drone images, m/px",
           Range{0.001, 10.0});
  set->Add("video_gsd_m_per_px", &video_gsd_m_per_px, "GSD of gt_video, m/px", Range{0.001, 10.0});
  set->Add("sample_gsd_m_per_px", &sample_gsd_m_per_px,
           "GSD of the training samples (the model's GSD), m/px", Range{0.001, 10.0});
  set->Add("window_width", &window_width, "window width (across the vehicle), px", Range{4, 256});
  set->Add("window_height", &window_height, "window height (along the vehicle), px", Range{4, 256});
  set->Add("context_pad_px", &context_pad_px,
           "context around each crop for the channel computation, px", Range{0, 64});
  set->Add("context_margin", &context_margin,
           "minimum margin beyond each vehicle end in the window, fraction of its length",
           Range{0.0, 2.0});
  set->Add("min_aspect", &min_aspect,
           "skip labelled boxes with long/short side ratio below this (orientation ambiguous)",
           Range{1.0, 10.0});
  set->Add("scale_jitter", &scale_jitter,
           "positives scaled by a log-uniform factor in [1/(1+j), 1+j]; 0 = off", Range{0.0, 1.0});
  set->Add("off_scale_factor", &off_scale_factor,
           "each vehicle also gives negatives scaled by 1/f and f (too small, too large); 0 = off",
           Range{0.0, 4.0});
  augment.DescribeFields(set);
  set->Add("negatives_per_image", &negatives_per_image, "random background samples per image",
           Range{0, 10000});
  set->Add("hard_negative_rounds", &hard_negative_rounds, "hard-negative mining rounds",
           Range{0, 10});
  set->Add("hard_negatives_per_image", &hard_negatives_per_image,
           "most hard negatives kept per image and round", Range{0, 10000});
  set->Add("mining_num_weak", &mining_num_weak, "trees of the intermediate (mining) models",
           Range{1, 8192});
  set->Add("holdout_fraction", &holdout_fraction, "fraction of images held out for evaluation",
           Range{0.0, 0.9});
  set->Add("holdout_by_sequence", &holdout_by_sequence,
           "hold out whole drone sequences (name before the last '_') instead of images");
  set->Add("seed", &seed, "seed of the split and of the random negatives", Range{0, 1e9});
  set->Add("threshold", &threshold, "score threshold stored in the model", Range{-100, 100});
  set->Add("evaluate_model", &evaluate_model,
           "evaluate this model on all images instead of training; empty = train");
  set->Add("max_images", &max_images, "use at most this many images per source; 0 = all",
           Range{0, 1e9});
  set->Add("video_frame_step", &video_frame_step, "use every n-th frame of gt_video",
           Range{1, 1e6});
}

void DetectorTrainingOptions::Check() const {
  CheckFields(*this);
  augment.Check();
  if (drone_dir.empty() && gt_video.empty() && simulate.empty()) {
    throw Error(
        "train_detector: give a source of vehicles (drone_dir, gt_video + gt, or simulate)");
  }
  if (!gt_video.empty() && gt.empty()) {
    throw Error("train_detector.gt: needed with train_detector.gt_video = " + gt_video);
  }
}

double RocAuc(const std::vector<double>& scores, const std::vector<int>& labels) {
  AEROSTACK_CHECK(scores.size() == labels.size());
  std::vector<size_t> order(scores.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] < scores[b]; });
  // Sum of positive ranks with mid-ranks for ties.
  double rank_sum = 0;
  long long pos = 0, neg = 0;
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && scores[order[j]] == scores[order[i]]) ++j;
    const double mid_rank = 0.5 * (static_cast<double>(i + 1) + static_cast<double>(j));
    for (size_t k = i; k < j; ++k) {
      if (labels[order[k]] > 0) {
        rank_sum += mid_rank;
        ++pos;
      } else {
        ++neg;
      }
    }
    i = j;
  }
  if (pos == 0 || neg == 0) return 0.5;
  return (rank_sum - 0.5 * static_cast<double>(pos) * (pos + 1)) / (static_cast<double>(pos) * neg);
}

void ExtractUprightCrop(const cv::Mat& grey, cv::Point2d center, double direction_rad, double scale,
                        bool mirror, int window_w, int window_h, int pad, cv::Mat* crop) {
  const int cw = window_w + 2 * pad, ch = window_h + 2 * pad;
  const cv::Point2d a(std::cos(direction_rad), std::sin(direction_rad));  // crop "up"
  cv::Point2d n(-a.y, a.x);                                               // crop "right"
  if (mirror) n = -n;
  // Continuous crop point q maps to image point center + (q_u * n - q_v * a) / scale,
  // with q relative to the crop centre; warpAffine indexes pixel centres.
  const double k = 1.0 / scale;
  const double du = -0.5 * cw + 0.5, dv = -0.5 * ch + 0.5;
  cv::Matx23d M(n.x * k, -a.x * k, center.x - 0.5 + (du * n.x - dv * a.x) * k,  //
                n.y * k, -a.y * k, center.y - 0.5 + (du * n.y - dv * a.y) * k);
  cv::warpAffine(grey, *crop, M, cv::Size(cw, ch), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar(127));
}

namespace {

struct Vehicle {
  cv::Point2d center;
  double direction = 0;  // long axis, image coordinates
  double length = 0, width = 0;
  int box = -1;  // index of its label in LabelledImage::boxes
};

// One image at the sample GSD with its labels.
struct LabelledImage {
  std::string name;
  cv::Mat grey;
  std::vector<Box> boxes;         // every label (negatives avoid all of them)
  std::vector<Vehicle> vehicles;  // the labels usable as positives
  bool holdout = false;
};

// Labels -> vehicles with an orientation (long axis), skipping ambiguous ones.
void AddVehicles(const DetectorTrainingOptions& o, LabelledImage* im) {
  for (size_t i = 0; i < im->boxes.size(); ++i) {
    const Box& b = im->boxes[i];
    const double long_side = std::max(b.w, b.h), short_side = std::min(b.w, b.h);
    if (short_side <= 0 || long_side / short_side < o.min_aspect) continue;
    if (b.x < 0.5 || b.y < 0.5 || b.right() > im->grey.cols - 0.5 ||
        b.bottom() > im->grey.rows - 0.5) {
      continue;  // touches the border: possibly cut off
    }
    Vehicle v;
    v.center = b.center();
    v.direction = b.w > b.h ? 0.0 : M_PI / 2;
    v.length = long_side;
    v.width = short_side;
    v.box = static_cast<int>(i);
    im->vehicles.push_back(v);
  }
}

std::vector<LabelledImage> LoadDroneImages(const DetectorTrainingOptions& o) {
  const fs::path dir(o.drone_dir);
  if (!fs::is_directory(dir / "images") || !fs::is_directory(dir / "labels")) {
    throw Error(o.drone_dir + ": expected the folders images/ and labels/ (YOLO data set)");
  }
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "images")) {
    const std::string ext = e.path().extension().string();
    if (ext == ".jpg" || ext == ".jpeg" || ext == ".png") names.push_back(e.path().filename());
  }
  std::sort(names.begin(), names.end(), NaturalLess);
  if (names.empty()) throw Error(o.drone_dir + "/images: no images");
  if (o.max_images > 0 && static_cast<int>(names.size()) > o.max_images) {
    // Evenly spaced subset, to keep the variety of the sequences.
    std::vector<std::string> subset;
    for (int i = 0; i < o.max_images; ++i) subset.push_back(names[i * names.size() / o.max_images]);
    names = subset;
  }
  std::vector<LabelledImage> images(names.size());
  const double factor = o.drone_gsd_m_per_px / o.sample_gsd_m_per_px;
  tbb::parallel_for(size_t{0}, names.size(), [&](size_t i) {
    LabelledImage& im = images[i];
    im.name = names[i];
    const std::string image_path = (dir / "images" / names[i]).string();
    const cv::Mat full = cv::imread(image_path, cv::IMREAD_GRAYSCALE);
    if (full.empty()) throw Error(image_path + ": cannot read image");
    const int w = std::max(1, static_cast<int>(std::lround(full.cols * factor)));
    const int h = std::max(1, static_cast<int>(std::lround(full.rows * factor)));
    cv::resize(full, im.grey, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    const std::string label_path =
        (dir / "labels" / fs::path(names[i]).replace_extension(".txt")).string();
    std::ifstream in(label_path);
    if (!in) throw Error(label_path + ": missing label file for " + image_path);
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream fields(line);
      int cls = -1;
      double cx, cy, bw, bh;
      if (!(fields >> cls >> cx >> cy >> bw >> bh) || !std::isfinite(cx) || !std::isfinite(cy) ||
          !(bw > 0) || !(bh > 0) || bw > 1.5 || bh > 1.5) {
        throw Error(
            fmt::format("{}:{}: expected \"class cx cy w h\" (normalised)", label_path, line_no));
      }
      if (cls != 0) continue;
      im.boxes.push_back(Box{(cx - 0.5 * bw) * w, (cy - 0.5 * bh) * h, bw * w, bh * h});
    }
    AddVehicles(o, &im);
  });
  return images;
}

std::vector<LabelledImage> LoadVideoFrames(const DetectorTrainingOptions& o) {
  const GroundTruth gt = ReadGroundTruth(o.gt);
  const auto by_frame = gt.ByFrame();
  auto source = FrameSource::Open(o.gt_video);
  const double factor = o.video_gsd_m_per_px / o.sample_gsd_m_per_px;
  std::vector<LabelledImage> images;
  cv::Mat frame;
  while (source->Read(&frame)) {
    const int index = source->frame_index();
    if (index % o.video_frame_step != 0) continue;
    auto it = by_frame.find(index);
    if (it == by_frame.end()) continue;
    LabelledImage im;
    im.name = fmt::format("{}#{}", o.gt_video, index);
    const int w = std::max(1, static_cast<int>(std::lround(frame.cols * factor)));
    const int h = std::max(1, static_cast<int>(std::lround(frame.rows * factor)));
    cv::resize(frame, im.grey, cv::Size(w, h), 0, 0,
               factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const double fx = static_cast<double>(w) / frame.cols, fy = static_cast<double>(h) / frame.rows;
    LabelledImage usable;
    for (const GtObject& g : it->second) {
      const Box b{g.box.x * fx, g.box.y * fy, g.box.w * fx, g.box.h * fy};
      im.boxes.push_back(b);
      if (g.consider && IsVehicle(g.object_class)) usable.boxes.push_back(b);
    }
    usable.grey = im.grey;
    AddVehicles(o, &usable);
    im.vehicles = usable.vehicles;
    images.push_back(std::move(im));
    if (o.max_images > 0 && static_cast<int>(images.size()) >= o.max_images) break;
  }
  if (source->truncated()) throw Error(source->truncation_message());
  return images;
}

std::vector<LabelledImage> SimulatedFrames(const DetectorTrainingOptions& o) {
  SimulationOptions so;
  so.preset = o.simulate;
  so.frames = o.simulate_frames;
  so.seed = o.simulate_seed;
  so.Check();
  Simulator simulator(so);
  const double factor = so.gsd_m_per_px / o.sample_gsd_m_per_px;
  std::vector<LabelledImage> images;
  SimulatedFrame frame;
  while (simulator.Next(&frame)) {
    if (frame.index % o.simulate_frame_step != 0 || frame.fault) continue;
    LabelledImage im;
    im.name = fmt::format("simulate-{}#{}", o.simulate, frame.index);
    const int w = std::max(1, static_cast<int>(std::lround(frame.image.cols * factor)));
    const int h = std::max(1, static_cast<int>(std::lround(frame.image.rows * factor)));
    cv::resize(frame.image, im.grey, cv::Size(w, h), 0, 0,
               factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const double fx = static_cast<double>(w) / frame.image.cols;
    const double fy = static_cast<double>(h) / frame.image.rows;
    for (const SimulatedObject& obj : frame.objects) {
      const Box& g = obj.gt.box;
      im.boxes.push_back(Box{g.x * fx, g.y * fy, g.w * fx, g.h * fy});
      if (!obj.gt.consider || !IsVehicle(obj.gt.object_class) || obj.body_pixels <= 0 ||
          obj.visible_pixels < o.simulate_min_visibility * obj.body_pixels ||
          obj.body_polygon.size() < 3) {
        continue;
      }
      // Extent of the body outline along and across the heading.
      const cv::Point2d a(std::cos(obj.heading_rad), std::sin(obj.heading_rad)), n(-a.y, a.x);
      cv::Point2d mean(0, 0);
      for (const cv::Point2d& p : obj.body_polygon) mean += p;
      mean *= 1.0 / obj.body_polygon.size();
      double lo_a = 1e300, hi_a = -1e300, lo_n = 1e300, hi_n = -1e300;
      for (const cv::Point2d& p : obj.body_polygon) {
        lo_a = std::min(lo_a, (p - mean).dot(a));
        hi_a = std::max(hi_a, (p - mean).dot(a));
        lo_n = std::min(lo_n, (p - mean).dot(n));
        hi_n = std::max(hi_n, (p - mean).dot(n));
      }
      Vehicle v;
      v.center = cv::Point2d((mean.x + 0.5 * (lo_a + hi_a) * a.x + 0.5 * (lo_n + hi_n) * n.x) * fx,
                             (mean.y + 0.5 * (lo_a + hi_a) * a.y + 0.5 * (lo_n + hi_n) * n.y) * fy);
      v.direction = obj.heading_rad;
      v.length = (hi_a - lo_a) * fx;
      v.width = (hi_n - lo_n) * fx;
      v.box = static_cast<int>(im.boxes.size()) - 1;
      if (v.length > 0 && v.width > 0) im.vehicles.push_back(v);
    }
    images.push_back(std::move(im));
    if (o.max_images > 0 && static_cast<int>(images.size()) >= o.max_images) break;
  }
  return images;
}

// Seeded Fisher-Yates (the standard library's shuffle is implementation-defined)
// over images, or over sequences (the name up to its last '_': "Drone2_(90).jpg"
// -> "Drone2"), holding out whole units until `fraction` of the images is reached.
void MarkHoldout(double fraction, int seed, bool by_sequence, std::vector<LabelledImage>* images) {
  std::vector<std::string> keys;
  std::vector<int> unit_of(images->size());
  for (size_t i = 0; i < images->size(); ++i) {
    const std::string& name = (*images)[i].name;
    const std::string key = by_sequence ? name.substr(0, name.rfind('_')) : name;
    auto it = std::find(keys.begin(), keys.end(), key);
    unit_of[i] = static_cast<int>(it - keys.begin());
    if (it == keys.end()) keys.push_back(key);
  }
  std::vector<size_t> order(keys.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::mt19937_64 rng(static_cast<uint64_t>(seed) * 0x9E3779B97F4A7C15ull + 17);
  for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  const size_t target = static_cast<size_t>(std::floor(fraction * images->size() + 0.5));
  std::vector<bool> held(keys.size(), false);
  size_t count = 0;
  for (size_t k = 0; k < order.size() && count < target; ++k) {
    const size_t unit_size = std::count(unit_of.begin(), unit_of.end(), static_cast<int>(order[k]));
    if (by_sequence && count > 0 && count + unit_size > target + target / 2) continue;
    held[order[k]] = true;
    count += unit_size;
  }
  for (size_t i = 0; i < images->size(); ++i) (*images)[i].holdout = held[unit_of[i]];
}

class SampleExtractor {
 public:
  SampleExtractor(const DetectorTrainingOptions& o, const ChannelOptions& c) : o_(o), c_(c) {
    offsets_ready_ = false;
  }

  // Appends the window features of the crop around `center`.
  void Add(const cv::Mat& grey, cv::Point2d center, double direction, double scale, bool mirror,
           int label, SampleSet* out) {
    ExtractUprightCrop(grey, center, direction, scale, mirror, o_.window_width, o_.window_height,
                       o_.context_pad_px, &crop_);
    ComputeChannels(c_, crop_, &scratch_, &channels_);
    if (!offsets_ready_) {
      offsets_ = WindowFeatureOffsets(c_, o_.window_width, o_.window_height, channels_.cells_w,
                                      channels_.cells_h);
      offsets_ready_ = true;
    }
    const int cell = o_.context_pad_px / c_.shrink;
    const float* base = channels_.data.data() + cell * channels_.cells_w + cell;
    row_.resize(offsets_.size());
    for (size_t f = 0; f < offsets_.size(); ++f) row_[f] = base[offsets_[f]];
    out->Add(row_.data(), label);
  }

 private:
  const DetectorTrainingOptions& o_;
  const ChannelOptions& c_;
  cv::Mat crop_;
  ChannelScratch scratch_;
  ChannelImage channels_;
  std::vector<int32_t> offsets_;
  std::vector<float> row_;
  bool offsets_ready_;
};

double FitScale(const DetectorTrainingOptions& o, const Vehicle& v) {
  const double m = 1.0 + 2.0 * o.context_margin;
  double s = 1.0;
  if (v.length * m > o.window_height) s = o.window_height / (v.length * m);
  if (v.width * m > o.window_width) s = std::min(s, o.window_width / (v.width * m));
  return s;
}

double Uniform(std::mt19937_64* rng) { return static_cast<double>((*rng)() >> 11) * 0x1.0p-53; }

// Positives (4 variants, or 2 without mirrors) and random negatives of one image.
void ExtractImageSamples(const DetectorTrainingOptions& o, const ChannelOptions& c,
                         const LabelledImage& im, uint64_t stream, bool mirrors, SampleSet* pos,
                         SampleSet* neg, Box* object_sum) {
  SampleExtractor extractor(o, c);
  // Its own stream, so that the negatives below do not depend on it.
  std::mt19937_64 jitter_rng(static_cast<uint64_t>(o.seed) * 1000033ull + stream);
  const double log_jitter = std::log1p(o.scale_jitter);
  for (const Vehicle& v : im.vehicles) {
    const double s = FitScale(o, v);
    for (int flip = 0; flip < 2; ++flip) {
      for (int mirror = 0; mirror < (mirrors ? 2 : 1); ++mirror) {
        const double k =
            o.scale_jitter > 0 ? std::exp(log_jitter * (2 * Uniform(&jitter_rng) - 1)) : 1.0;
        extractor.Add(im.grey, v.center, v.direction + flip * M_PI, s * k, mirror == 1, 1, pos);
      }
    }
    if (o.off_scale_factor > 1 && neg != nullptr) {
      const bool flip = Uniform(&jitter_rng) < 0.5, mirror = Uniform(&jitter_rng) < 0.5;
      const double direction = v.direction + (flip ? M_PI : 0.0);
      extractor.Add(im.grey, v.center, direction, s / o.off_scale_factor, mirror, -1, neg);
      extractor.Add(im.grey, v.center, direction, s * o.off_scale_factor, !mirror, -1, neg);
    }
    if (object_sum != nullptr) {
      object_sum->w += v.width * s;
      object_sum->h += v.length * s;
    }
  }
  std::mt19937_64 rng(static_cast<uint64_t>(o.seed) * 1000003ull + stream);
  const double obj_len = 0.5 * o.window_height, obj_wid = 0.45 * o.window_width;
  int made = 0;
  for (int attempt = 0; attempt < 20 * o.negatives_per_image && made < o.negatives_per_image;
       ++attempt) {
    const cv::Point2d center(Uniform(&rng) * im.grey.cols, Uniform(&rng) * im.grey.rows);
    const double direction = Uniform(&rng) * 2 * M_PI;
    const bool mirror = Uniform(&rng) < 0.5;
    const Box hull = OrientedBox{center, obj_len, obj_wid, direction}.Hull();
    bool clear = true;
    for (const Box& b : im.boxes) clear &= IoU(hull, b) < 0.1;
    if (!clear) continue;
    extractor.Add(im.grey, center, direction, 1.0, mirror, -1, neg);
    ++made;
  }
}

Box RotateBox(const Box& b, int quarter_turns, int w, int h) {
  switch (quarter_turns) {
    case 1:
      return {h - b.bottom(), b.x, b.h, b.w};  // 90 degrees clockwise
    case 2:
      return {w - b.right(), h - b.bottom(), b.w, b.h};
    case 3:
      return {b.y, w - b.right(), b.h, b.w};
    default:
      return b;
  }
}

void RotateImage(const cv::Mat& in, int quarter_turns, cv::Mat* out) {
  if (quarter_turns == 0) {
    in.copyTo(*out);
  } else {
    cv::rotate(in, *out,
               quarter_turns == 1   ? cv::ROTATE_90_CLOCKWISE
               : quarter_turns == 2 ? cv::ROTATE_180
                                    : cv::ROTATE_90_COUNTERCLOCKWISE);
  }
}

// Scans one training image and returns its best-scoring false alarms.
void MineImage(const DetectorTrainingOptions& o, const ChannelOptions& c,
               const VehicleDetector& detector, const LabelledImage& im, SampleSet* hard) {
  const DetectorModel& m = detector.model();
  struct Candidate {
    ScoredBox box;
    int turns;
    double factor;
  };
  std::vector<Candidate> candidates;
  cv::Mat rotated;
  std::vector<ScoredBox> boxes;
  for (int turns = 0; turns < 4; ++turns) {
    RotateImage(im.grey, turns, &rotated);
    std::vector<Box> truth;
    for (const Box& b : im.boxes) truth.push_back(RotateBox(b, turns, im.grey.cols, im.grey.rows));
    for (double factor : detector.options().ParsedScales()) {
      boxes.clear();
      detector.ScanScale(rotated, {}, factor, o.threshold, &boxes);
      NonMaximumSuppression(0.5, &boxes);
      for (const ScoredBox& b : boxes) {
        bool clear = true;
        for (const Box& t : truth) clear &= IoU(b.box, t) < 0.3;
        if (clear) candidates.push_back({b, turns, factor});
      }
    }
  }
  std::stable_sort(
      candidates.begin(), candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.box.score > b.box.score; });
  if (static_cast<int>(candidates.size()) > o.hard_negatives_per_image) {
    candidates.resize(o.hard_negatives_per_image);
  }
  SampleExtractor extractor(o, c);
  for (const Candidate& cand : candidates) {
    RotateImage(im.grey, cand.turns, &rotated);
    // Window centre from the object box: box = (window origin + object box) / factor.
    const cv::Point2d window_center(
        cand.box.box.x + (0.5 * m.window_width - m.object_box.x) / cand.factor,
        cand.box.box.y + (0.5 * m.window_height - m.object_box.y) / cand.factor);
    extractor.Add(rotated, window_center, -M_PI / 2, cand.factor, false, -1, hard);
  }
}

// Greedy one-to-one matching at IoU >= 0.1; detections on do-not-care labels are ignored.
void CountDetections(const std::vector<ScoredBox>& detections, const std::vector<Box>& targets,
                     const std::vector<Box>& dont_care, DetectorTrainingReport* r) {
  std::vector<bool> used(targets.size(), false);
  for (const ScoredBox& d : detections) {
    int best = -1;
    double best_iou = 0.1;
    for (size_t t = 0; t < targets.size(); ++t) {
      const double iou = IoU(d.box, targets[t]);
      if (!used[t] && iou >= best_iou) {
        best = static_cast<int>(t);
        best_iou = iou;
      }
    }
    if (best >= 0) {
      used[best] = true;
      ++r->detection_tp;
      continue;
    }
    bool ignored = false;
    for (const Box& b : dont_care) ignored |= IoU(d.box, b) >= 0.1;
    for (size_t t = 0; t < targets.size(); ++t) ignored |= IoU(d.box, targets[t]) >= 0.1;
    if (!ignored) ++r->detection_fp;
  }
  for (bool u : used) r->detection_fn += u ? 0 : 1;
}

template <typename Fn>
void ForEachImage(const std::vector<LabelledImage>& images, bool holdout, Fn fn,
                  std::vector<SampleSet>* per_image, int num_features) {
  per_image->assign(images.size(), SampleSet{});
  for (SampleSet& s : *per_image) s.num_features = num_features;
  tbb::parallel_for(size_t{0}, images.size(), [&](size_t i) {
    if (images[i].holdout == holdout) fn(i, &(*per_image)[i]);
  });
}

SampleSet Concatenate(const std::vector<SampleSet>& parts, int num_features) {
  SampleSet all;
  all.num_features = num_features;
  for (const SampleSet& p : parts) all.Append(p);
  return all;
}

// Held-out evaluation: window ROC AUC and precision/recall, and detection on
// whole held-out images.
void Evaluate(const DetectorTrainingOptions& o, const ChannelOptions& channels,
              const DetectorOptions& scan, const std::vector<LabelledImage>& images,
              const DetectorModel& model, DetectorTrainingReport* report) {
  DetectorTrainingReport& r = *report;
  const int dim = model.feature_dim();
  if (r.holdout_images > 0) {
    // Held-out windows at the vehicles' own size.
    DetectorTrainingOptions plain = o;
    plain.scale_jitter = 0;
    plain.off_scale_factor = 0;
    std::vector<SampleSet> hp(images.size()), hn(images.size());
    tbb::parallel_for(size_t{0}, images.size(), [&](size_t i) {
      hp[i].num_features = hn[i].num_features = dim;
      if (images[i].holdout) {
        ExtractImageSamples(plain, channels, images[i], 7919 * (i + 1), false, &hp[i], &hn[i],
                            nullptr);
      }
    });
    const SampleSet held_pos = Concatenate(hp, dim), held_neg = Concatenate(hn, dim);
    r.holdout_positives = held_pos.size();
    r.holdout_negatives = held_neg.size();
    std::vector<double> scores;
    std::vector<int> labels;
    int tp = 0, fp = 0;
    for (const SampleSet* s : {&held_pos, &held_neg}) {
      for (int i = 0; i < s->size(); ++i) {
        const double h = model.trees.Score(s->row(i));
        scores.push_back(h);
        labels.push_back(s->labels[i]);
        if (h > o.threshold) (s->labels[i] > 0 ? tp : fp) += 1;
      }
    }
    r.holdout_auc = RocAuc(scores, labels);
    r.holdout_precision = tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 0.0;
    r.holdout_recall = r.holdout_positives > 0 ? static_cast<double>(tp) / r.holdout_positives : 0;

    // Whole held-out images, rotated by 0 and 90 degrees: vehicles whose long
    // axis is vertical are targets, all other labels are do-not-care.
    const VehicleDetector detector(scan, model);
    std::vector<DetectorTrainingReport> counts(images.size());
    tbb::parallel_for(size_t{0}, images.size(), [&](size_t i) {
      if (!images[i].holdout) return;
      const LabelledImage& im = images[i];
      for (int turns = 0; turns < 2; ++turns) {
        SearchPatch patch;
        RotateImage(im.grey, turns, &patch.image);
        // Targets: vehicles upright (within 15 degrees) after the rotation.
        std::vector<bool> is_target(im.boxes.size(), false);
        for (const Vehicle& v : im.vehicles) {
          is_target[v.box] = std::fabs(std::sin(v.direction + turns * M_PI / 2)) > 0.966;
        }
        std::vector<Box> targets, dont_care;
        for (size_t b = 0; b < im.boxes.size(); ++b) {
          const Box rb = RotateBox(im.boxes[b], turns, im.grey.cols, im.grey.rows);
          (is_target[b] ? targets : dont_care).push_back(rb);
        }
        std::vector<ScoredBox> detections;
        detector.Detect(patch, &detections);
        CountDetections(detections, targets, dont_care, &counts[i]);
      }
    });
    for (const auto& c : counts) {
      r.detection_tp += c.detection_tp;
      r.detection_fp += c.detection_fp;
      r.detection_fn += c.detection_fn;
    }
    const int tpd = r.detection_tp;
    r.detection_precision = tpd + r.detection_fp > 0 ? double(tpd) / (tpd + r.detection_fp) : 0;
    r.detection_recall = tpd + r.detection_fn > 0 ? double(tpd) / (tpd + r.detection_fn) : 0;
  }
}

// Appends o.augment.copies degraded copies of every training image (same
// labels), in image order, each with its own seeded draws.
void AddDegradedCopies(const DetectorTrainingOptions& o, std::vector<LabelledImage>* images) {
  std::vector<size_t> training;
  for (size_t i = 0; i < images->size(); ++i) {
    if (!(*images)[i].holdout) training.push_back(i);
  }
  const size_t copies = static_cast<size_t>(o.augment.copies);
  std::vector<LabelledImage> made(training.size() * copies);
  tbb::parallel_for(size_t{0}, made.size(), [&](size_t k) {
    const LabelledImage& src = (*images)[training[k / copies]];
    LabelledImage& copy = made[k];
    copy.name = src.name;
    copy.boxes = src.boxes;
    copy.vehicles = src.vehicles;
    const uint64_t seed = static_cast<uint64_t>(o.seed) * 1000003ull + 7777 + k;
    DegradeTrainingImage(o.augment, o.sample_gsd_m_per_px, src.grey, seed, &copy.grey);
  });
  for (auto& im : made) images->push_back(std::move(im));
}

}  // namespace

DetectorModel TrainDetector(const DetectorTrainingOptions& o, const BoostOptions& boost,
                            const ChannelOptions& channels, DetectorTrainingReport* report) {
  o.Check();
  boost.Check();
  channels.Check();
  if (o.window_width % channels.shrink != 0 || o.window_height % channels.shrink != 0 ||
      o.context_pad_px % channels.shrink != 0) {
    throw Error(
        fmt::format("train_detector: window {}x{} and context_pad_px {} must be multiples of "
                    "detector_channels.shrink = {}",
                    o.window_width, o.window_height, o.context_pad_px, channels.shrink));
  }
  const Stopwatch clock;
  DetectorTrainingReport& r = *report;
  r = {};
  std::vector<LabelledImage> images;
  if (!o.drone_dir.empty()) {
    auto drone = LoadDroneImages(o);
    MarkHoldout(o.holdout_fraction, o.seed, o.holdout_by_sequence, &drone);
    for (auto& im : drone) images.push_back(std::move(im));
  }
  if (!o.gt_video.empty()) {
    auto video = LoadVideoFrames(o);
    MarkHoldout(o.holdout_fraction, o.seed + 1, false, &video);
    for (auto& im : video) images.push_back(std::move(im));
  }
  if (!o.simulate.empty()) {
    auto simulated = SimulatedFrames(o);
    MarkHoldout(o.holdout_fraction, o.seed + 2, false, &simulated);
    for (auto& im : simulated) images.push_back(std::move(im));
  }
  if (!o.evaluate_model.empty()) {
    for (auto& im : images) im.holdout = true;
  }
  for (const auto& im : images) (im.holdout ? r.holdout_images : r.train_images) += 1;
  r.log.push_back(fmt::format("loaded {} images ({} training, {} held out) in {:.1f} s",
                              images.size(), r.train_images, r.holdout_images,
                              clock.ElapsedMs() / 1000));
  if (o.evaluate_model.empty() && o.augment.copies > 0) {
    AddDegradedCopies(o, &images);
    r.log.push_back(fmt::format("added {} degraded copies of each training image ({:.1f} s)",
                                o.augment.copies, clock.ElapsedMs() / 1000));
  }

  DetectorModel model;
  model.channels = channels;
  model.window_width = o.window_width;
  model.window_height = o.window_height;
  model.gsd_m_per_px = o.sample_gsd_m_per_px;
  model.threshold = o.threshold;
  const int dim = model.feature_dim();
  // Hard-negative mining and the held-out detection scan still images at the
  // model's own threshold with settings of their own, not the detector's
  // run-time defaults (tuned for video: a low threshold, windows partly
  // outside the frame, coarse scales for trucks; they move with the
  // pipeline), so that the command of models/README.md keeps reproducing the
  // shipped model (detection/shipped_model_slow_test): scales around the
  // vehicles' size, windows at least half inside the image, NMS at IoU 0.3
  // and Dollar's constant soft cascade at -1.
  DetectorOptions scan;
  scan.model_gsd_m_per_px = scan.gsd_m_per_px = o.sample_gsd_m_per_px;
  scan.use_model_threshold = true;
  scan.scales = "1,0.8,0.666667";
  scan.nms_iou = 0.3;
  scan.min_valid_fraction = 0.5;
  scan.cascade_threshold = -1.0;
  if (!o.evaluate_model.empty()) {
    model = LoadDetectorModel(o.evaluate_model);
    model.threshold = o.threshold;  // evaluate at train_detector.threshold
    if (model.window_width != o.window_width || model.window_height != o.window_height ||
        model.gsd_m_per_px != o.sample_gsd_m_per_px || !(model.channels == channels)) {
      throw Error(o.evaluate_model +
                  ": window, GSD or channel configuration differs from the training options");
    }
    r.log.push_back("evaluating " + o.evaluate_model + " on all images (no training)");
    Evaluate(o, channels, scan, images, model, &r);
    r.seconds = clock.ElapsedMs() / 1000;
    return model;
  }

  // Training samples.
  std::vector<SampleSet> pos_parts(images.size()), neg_parts(images.size());
  std::vector<Box> object_sums(images.size());
  tbb::parallel_for(size_t{0}, images.size(), [&](size_t i) {
    pos_parts[i].num_features = neg_parts[i].num_features = dim;
    if (!images[i].holdout) {
      ExtractImageSamples(o, channels, images[i], i, true, &pos_parts[i], &neg_parts[i],
                          &object_sums[i]);
    }
  });
  SampleSet train = Concatenate(pos_parts, dim);
  r.train_positives = train.size();
  if (r.train_positives == 0) throw Error("train_detector: no usable positive samples");
  train.Append(Concatenate(neg_parts, dim));
  r.train_negatives = train.size() - r.train_positives;
  double obj_w = 0, obj_h = 0;
  for (const Box& b : object_sums) obj_w += b.w, obj_h += b.h;
  const double num_vehicles = r.train_positives / 4.0;
  obj_w /= num_vehicles;
  obj_h /= num_vehicles;
  model.object_box = {0.5 * (o.window_width - obj_w), 0.5 * (o.window_height - obj_h), obj_w,
                      obj_h};
  r.log.push_back(
      fmt::format("training samples: {} positive (4 per vehicle), {} random negative; mean vehicle "
                  "{:.1f}x{:.1f} "
                  "px in the {}x{} window ({:.1f} s)",
                  r.train_positives, r.train_negatives, obj_w, obj_h, o.window_width,
                  o.window_height, clock.ElapsedMs() / 1000));

  for (int round = 0; round <= o.hard_negative_rounds; ++round) {
    BoostOptions b = boost;
    if (round < o.hard_negative_rounds) b.num_weak = std::min(boost.num_weak, o.mining_num_weak);
    model.trees = TrainRealAdaBoost(b, train);
    r.log.push_back(fmt::format("round {}: {} trees on {} samples ({:.1f} s)", round, b.num_weak,
                                train.size(), clock.ElapsedMs() / 1000));
    if (round == o.hard_negative_rounds) break;
    const VehicleDetector detector(scan, model);
    std::vector<SampleSet> hard_parts;
    ForEachImage(
        images, false,
        [&](size_t i, SampleSet* out) { MineImage(o, channels, detector, images[i], out); },
        &hard_parts, dim);
    const SampleSet hard = Concatenate(hard_parts, dim);
    r.hard_negatives += hard.size();
    r.train_negatives += hard.size();
    train.Append(hard);
    r.log.push_back(fmt::format("round {}: mined {} hard negatives ({:.1f} s)", round, hard.size(),
                                clock.ElapsedMs() / 1000));
  }

  Evaluate(o, channels, scan, images, model, &r);
  r.seconds = clock.ElapsedMs() / 1000;
  return model;
}

}  // namespace aerostack
