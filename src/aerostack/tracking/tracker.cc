#include "aerostack/tracking/tracker.h"

#include <algorithm>
#include <cmath>

#include "aerostack/util/hungarian.h"
#include "aerostack/util/options.h"

namespace aerostack {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMpsToKmh = 3.6;
// Below this ground speed a track's velocity gives no direction to tell
// "along" from "across" for duplicate_max_across, m/s.
constexpr double kMinDuplicateDirectionSpeedMps = 1.0;

double HeadingDeg(cv::Point2d v) {
  double deg = std::atan2(v.x, -v.y) * 180.0 / kPi;
  if (deg < 0) deg += 360.0;
  return deg;
}

}  // namespace

std::string_view ToString(TrackerKind k) {
  switch (k) {
    case TrackerKind::kOff:
      return "off";
    case TrackerKind::kAerostack:
      return "aerostack";
    case TrackerKind::kSort:
      return "sort";
  }
  return "?";
}

bool FromString(std::string_view s, TrackerKind* k) {
  return EnumFromString(s, {TrackerKind::kOff, TrackerKind::kAerostack, TrackerKind::kSort}, k);
}

void TrackingOptions::DescribeFields(OptionSet* set) {
  set->AddEnum("tracker", &tracker,
               "track ids: aerostack (camera-compensated, stacks as identity cues), sort (the "
               "SORT baseline, image coordinates) or off",
               {TrackerKind::kOff, TrackerKind::kAerostack, TrackerKind::kSort});
  set->Add("confirm_hits", &confirm_hits, "matched frames before a track is confirmed",
           Range{1, 1000});
  set->Add("stack_confirms", &stack_confirms,
           "a detection from a stack confirms its new track at once (aerostack)");
  set->Add("max_coast_s", &max_coast_s,
           "how long a confirmed track coasts without detection before it ends, s (aerostack)",
           Range{0.0, 60.0});
  set->Add("gate_chi2", &gate_chi2,
           "gate on the squared Mahalanobis distance of a detection centre (aerostack)",
           Range{0.1, 1000.0});
  set->Add("min_iou", &min_iou,
           "pairs overlapping at least this IoU are allowed outside the gate (aerostack)",
           Range{0.0, 1.0});
  set->Add("birth_overlap", &birth_overlap,
           "an unassigned detection covering this fraction of the smaller of its and a confirmed "
           "track's box starts no track (aerostack; 1 = off)",
           Range{0.001, 1.0});
  set->Add("duplicate_overlap", &duplicate_overlap,
           "a confirmed track whose box keeps covering this fraction of the smaller of its and an "
           "older confirmed track's box for duplicate_s ends (aerostack; 1 = off)",
           Range{0.001, 1.0});
  set->Add(
      "duplicate_s", &duplicate_s,
      "how long a confirmed track may overlap an older one by duplicate_overlap, s (aerostack)",
      Range{0.0, 60.0});
  set->Add("duplicate_max_across", &duplicate_max_across,
           "two overlapping tracks are duplicates only if their centres lie within this many short "
           "box sides across the older one's motion (aerostack)",
           Range{0.0, 100.0});
  set->Add("stack_bonus", &stack_bonus,
           "assignment weight added for a detection from the stack the track last took",
           Range{0.0, 10.0});
  set->Add("accel_sigma_mps2", &accel_sigma_mps2, "process noise: vehicle acceleration, m/s^2",
           Range{0.01, 100.0});
  set->Add("sort_accel_sigma_mps2", &sort_accel_sigma_mps2,
           "SORT baseline: process noise, vehicle acceleration, m/s^2", Range{0.01, 100.0});
  set->Add("position_sigma_px", &position_sigma_px, "detection centre noise, px",
           Range{0.01, 100.0});
  set->Add("initial_speed_sigma_kmh", &initial_speed_sigma_kmh,
           "velocity spread of a new track, km/h", Range{0.1, 1000.0});
  set->Add("filtered_boxes", &filtered_boxes,
           "with --tracks-only, a confirmed track's boxes are its filtered centre and smoothed "
           "size (false: the detector's boxes)");
  set->Add("size_smoothing", &size_smoothing,
           "weight of a new detection's size in the track's box (1 = no smoothing)",
           Range{0.01, 1.0});
  set->Add("sort_min_iou", &sort_min_iou, "SORT baseline: minimum IoU of an assignment",
           Range{0.0, 1.0});
  set->Add("sort_max_age", &sort_max_age,
           "SORT baseline: frames without detection before a track is dropped", Range{0, 1000});
  set->Add("trail_frames", &trail_frames, "frames of trail drawn behind each track in --video",
           Range{0, 10000});
  set->Add("path_step_s", &path_step_s,
           "path length and mean speed sum the track's steps of at least this long, s (0 = every "
           "hit)",
           Range{0.0, 60.0});
  set->Add("border_margin_px", &border_margin_px,
           "a box this close to the image border is cut by it and left out of the mean speed, px "
           "(-1 = every box counts)",
           Range{-1.0, 1000.0});
}

void TrackingOptions::Check() const { CheckFields(*this); }

Tracker::Tracker(const TrackingOptions& options, double gsd_m_per_px, double fps)
    : options_(options), gsd_m_per_px_(gsd_m_per_px), fps_(fps) {
  options_.Check();
  CheckOption(gsd_m_per_px > 0, "pipeline", "gsd_m_per_px", gsd_m_per_px, "must be > 0");
  CheckOption(fps > 0, "pipeline", "fps", fps, "must be > 0");
}

void Tracker::PathMeter::Add(cv::Point2d pos, double time_s, double step_s, double gsd_m_per_px) {
  if (first_time_s < 0) {
    first_time_s = time_s;
    anchor = pos;
    anchor_time_s = time_s;
  } else if (time_s - anchor_time_s >= step_s) {
    length_m += std::hypot(pos.x - anchor.x, pos.y - anchor.y) * gsd_m_per_px;
    anchor = pos;
    anchor_time_s = time_s;
  }
  last = pos;
  last_time_s = time_s;
}

void Tracker::PathMeter::Warp(const Homography& H_curr_from_prev) {
  anchor = Apply(H_curr_from_prev, anchor);
  last = Apply(H_curr_from_prev, last);
}

double Tracker::PathMeter::LengthM(double gsd_m_per_px) const {
  return length_m + std::hypot(last.x - anchor.x, last.y - anchor.y) * gsd_m_per_px;
}

Box Tracker::PredictedBox(const Track& t) const {
  const cv::Point2d c = t.filter.position();
  return {c.x - 0.5 * t.w, c.y - 0.5 * t.h, t.w, t.h};
}

void Tracker::EndTrack(const Track& t, std::vector<TrackSummary>* finished) const {
  if (t.id < 0 || finished == nullptr) return;
  TrackSummary s;
  s.id = t.id;
  s.first_frame = t.first_frame;
  s.last_frame = t.last_frame;
  s.frames = t.hits;
  s.duration_s = t.last_hit_time_s - t.first_time_s;
  const PathMeter& path = t.in_view_path.SpanS() > 0 && t.in_view_path.SpanS() >= 0.5 * s.duration_s
                              ? t.in_view_path
                              : t.path;
  const double span_s = path.SpanS();
  s.mean_speed_kmh = span_s > 0 ? path.LengthM(gsd_m_per_px_) / span_s * kMpsToKmh : 0.0;
  s.path_length_m = s.mean_speed_kmh / kMpsToKmh * s.duration_s;
  s.max_speed_kmh = t.max_speed_kmh;
  finished->push_back(s);
}

void Tracker::Finish(std::vector<TrackSummary>* finished) {
  for (const Track& t : tracks_) EndTrack(t, finished);
  tracks_.clear();
}

std::vector<TrackTrail> Tracker::Trails() const {
  std::vector<TrackTrail> out;
  for (const Track& t : tracks_) {
    if (t.id < 0) continue;
    out.push_back({t.id, {t.trail.begin(), t.trail.end()}});
  }
  return out;
}

void Tracker::EndDuplicates(double time_s, std::vector<TrackSummary>* finished) {
  // Confirmed ids grow with age, so the older of two tracks has the smaller id.
  const size_t n = tracks_.size();
  boxes_.resize(n);
  for (size_t i = 0; i < n; ++i) boxes_[i] = PredictedBox(tracks_[i]);
  ended_.assign(n, 0);
  for (size_t j = 0; j < n; ++j) {
    Track& t = tracks_[j];
    bool shadowed = false;
    for (size_t i = 0; i < n && t.id >= 0 && !shadowed; ++i) {
      const Track& older = tracks_[i];
      if (older.id < 0 || older.id >= t.id) continue;
      if (IntersectionOverSmaller(boxes_[i], boxes_[j]) < options_.duplicate_overlap) continue;
      // Boxes on one vehicle lie along its motion (front and rear) or on
      // each other; neighbours in two lanes lie side by side.
      const cv::Point2d v = older.filter.velocity();
      const double speed = std::hypot(v.x, v.y);
      if (speed * gsd_m_per_px_ >= kMinDuplicateDirectionSpeedMps) {
        const cv::Point2d d = boxes_[j].center() - boxes_[i].center();
        const double across = std::abs(d.x * v.y - d.y * v.x) / speed;
        const double short_side = std::min({boxes_[i].w, boxes_[i].h, boxes_[j].w, boxes_[j].h});
        if (across > options_.duplicate_max_across * short_side) continue;
      }
      shadowed = true;
    }
    if (!shadowed) {
      t.shadowed_since_s = -1;
      continue;
    }
    if (t.shadowed_since_s < 0) t.shadowed_since_s = time_s;
    ended_[j] = time_s - t.shadowed_since_s >= options_.duplicate_s;
  }
  size_t live = 0;
  for (size_t j = 0; j < n; ++j) {
    if (ended_[j]) {
      EndTrack(tracks_[j], finished);
      continue;
    }
    if (live != j) tracks_[live] = std::move(tracks_[j]);
    ++live;
  }
  tracks_.erase(tracks_.begin() + static_cast<std::ptrdiff_t>(live), tracks_.end());
}

void Tracker::Update(const TrackerFrame& frame, std::vector<Detection>* detections,
                     std::vector<TrackSummary>* finished) {
  const bool sort = options_.tracker == TrackerKind::kSort;
  const double dt = have_time_ ? std::max(0.0, frame.time_s - last_time_s_) : 0.0;
  have_time_ = true;
  last_time_s_ = frame.time_s;
  last_frame_ = frame.frame;

  // Cut: no camera motion, so no prediction can carry a track over.
  if (!sort && !frame.registered) Finish(finished);

  for (Track& t : tracks_) {
    if (!sort) {
      const cv::Point2d c0 = t.filter.position();
      const double scale =
          std::sqrt(std::abs(cv::determinant(HomographyJacobian(frame.H_curr_from_prev, c0))));
      t.filter.WarpBy(frame.H_curr_from_prev);
      if (std::isfinite(scale) && scale > 0) {
        t.w *= scale;
        t.h *= scale;
      }
      t.path.Warp(frame.H_curr_from_prev);
      t.in_view_path.Warp(frame.H_curr_from_prev);
      for (cv::Point2d& p : t.trail) p = Apply(frame.H_curr_from_prev, p);
    }
    t.filter.Predict(dt);
  }

  const int rows = static_cast<int>(tracks_.size());
  const int cols = static_cast<int>(detections->size());
  std::vector<int> track_of_det(cols, -1);
  std::vector<char> matched(rows, 0);
  // aerostack: confirmed tracks choose first, tentative ones take what is
  // left (a new track's wide gate must not steal a confirmed track's
  // detection); sort: one assignment over all tracks, as published.
  for (int pass = 0; pass < (sort ? 1 : 2); ++pass) {
    weights_.assign(static_cast<size_t>(rows) * cols, 0.0);
    allowed_.assign(static_cast<size_t>(rows) * cols, 0);
    for (int r = 0; r < rows; ++r) {
      const Track& t = tracks_[r];
      if (!sort && (t.id >= 0) != (pass == 0)) continue;
      const Box pred = PredictedBox(t);
      for (int c = 0; c < cols; ++c) {
        if (track_of_det[c] >= 0) continue;
        const Detection& d = (*detections)[c];
        const double iou = IoU(pred, d.box);
        const size_t k = static_cast<size_t>(r) * cols + c;
        if (sort) {
          allowed_[k] = iou >= options_.sort_min_iou && iou > 0;
          weights_[k] = iou;
          continue;
        }
        const double d2 = t.filter.Mahalanobis2(d.box.center());
        const bool same_stack = d.stack_id >= 0 && d.stack_id == t.last_stack_id;
        allowed_[k] = d2 <= options_.gate_chi2 || (iou >= options_.min_iou && iou > 0) ||
                      (same_stack && d2 <= 4 * options_.gate_chi2);
        weights_[k] = iou + std::exp(-0.5 * d2) + (same_stack ? options_.stack_bonus : 0.0);
      }
    }
    for (const AssignmentPair& p : MaxWeightAssignment(weights_, allowed_, rows, cols)) {
      track_of_det[p.col] = p.row;
      matched[p.row] = 1;
    }
  }
  const double speed_scale = gsd_m_per_px_ * kMpsToKmh;  // px/s -> km/h
  const double margin = options_.border_margin_px;
  const auto cut_by_border = [&](const Box& b) {
    if (margin < 0 || frame.image_size.empty()) return false;
    return b.x <= margin || b.y <= margin || b.x + b.w >= frame.image_size.width - margin ||
           b.y + b.h >= frame.image_size.height - margin;
  };
  const auto apply = [&](Track& t, Detection& d, bool first) {
    const cv::Point2d z = d.box.center();
    if (!first) t.filter.Update(z);
    const double a = options_.size_smoothing;
    t.w = first ? d.box.w : (1 - a) * t.w + a * d.box.w;
    t.h = first ? d.box.h : (1 - a) * t.h + a * d.box.h;
    const cv::Point2d pos = t.filter.position();
    t.path.Add(pos, frame.time_s, options_.path_step_s, gsd_m_per_px_);
    if (!cut_by_border(d.box)) {
      t.in_view_path.Add(pos, frame.time_s, options_.path_step_s, gsd_m_per_px_);
    }
    ++t.hits;
    t.missed_frames = 0;
    t.last_frame = frame.frame;
    t.last_hit_time_s = frame.time_s;
    t.last_stack_id = d.stack_id;
    t.trail.push_back(pos);
    while (static_cast<int>(t.trail.size()) > std::max(1, options_.trail_frames)) {
      t.trail.pop_front();
    }
    if (t.id < 0 && (t.hits >= options_.confirm_hits ||
                     (!sort && options_.stack_confirms && d.stack_id >= 0))) {
      t.id = next_id_++;
    }
    if (t.id >= 0) {
      d.id = t.id;
      if (t.hits >= 2) {
        if (options_.filtered_boxes) d.box = Box{pos.x - 0.5 * t.w, pos.y - 0.5 * t.h, t.w, t.h};
        const cv::Point2d v = t.filter.velocity();
        const double speed = std::hypot(v.x, v.y) * speed_scale;
        if (t.hits >= options_.confirm_hits) t.max_speed_kmh = std::max(t.max_speed_kmh, speed);
        d.has_motion = true;
        d.vx_px = v.x / fps_;
        d.vy_px = v.y / fps_;
        d.speed_kmh = speed;
        d.heading_deg = HeadingDeg(v);
      }
    }
  };

  for (int c = 0; c < cols; ++c) {
    Detection& d = (*detections)[c];
    d.id = -1;
    d.has_motion = false;
    if (track_of_det[c] >= 0) apply(tracks_[track_of_det[c]], d, false);
  }

  // Misses: tentative tracks drop out, confirmed ones coast until too old.
  // The live tracks move to the front, in order.
  int live = 0;
  for (int r = 0; r < rows; ++r) {
    Track& t = tracks_[r];
    if (!matched[r]) {
      ++t.missed_frames;
      const bool expired =
          t.id < 0 || (sort ? t.missed_frames > options_.sort_max_age
                            : frame.time_s - t.last_hit_time_s > options_.max_coast_s);
      if (expired) {
        EndTrack(t, finished);
        continue;
      }
    }
    if (live != r) tracks_[live] = std::move(t);
    ++live;
  }
  tracks_.erase(tracks_.begin() + live, tracks_.end());
  if (!sort && options_.duplicate_overlap < 1) EndDuplicates(frame.time_s, finished);

  const double accel_px =
      (sort ? options_.sort_accel_sigma_mps2 : options_.accel_sigma_mps2) / gsd_m_per_px_;
  const double speed0_px = options_.initial_speed_sigma_kmh / speed_scale;
  const size_t existing = tracks_.size();
  for (int c = 0; c < cols; ++c) {
    if (track_of_det[c] >= 0) continue;
    Detection& d = (*detections)[c];
    // A second box on a confirmed track's vehicle starts no track.
    bool covered = false;
    for (size_t i = 0; i < existing && !covered && !sort && options_.birth_overlap < 1; ++i) {
      if (tracks_[i].id < 0) continue;
      covered = IntersectionOverSmaller(PredictedBox(tracks_[i]), d.box) >= options_.birth_overlap;
    }
    if (covered) continue;
    Track t{
        ConstantVelocityFilter(d.box.center(), accel_px, options_.position_sigma_px, speed0_px)};
    t.first_frame = frame.frame;
    t.first_time_s = frame.time_s;
    apply(t, d, true);
    tracks_.push_back(std::move(t));
  }
}

}  // namespace aerostack
