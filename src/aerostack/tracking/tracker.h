// Multi-object tracker: one id per vehicle while it is in view, with its
// velocity, ground speed and path.
//
// Per frame (frame time t from FrameResult::time_s, so dropped frames give
// the right motion):
//  * aerostack (default): every track's constant-velocity Kalman filter
//    (kalman.h) is carried into the new image by the camera homography
//    H_curr_from_prev and predicted by t - t_prev; an unregistered frame (a
//    cut, no trustworthy camera motion) ends every track. Tracks and
//    detections are assigned by the maximum-weight one-to-one assignment
//    (util/hungarian.h), confirmed tracks first, then tentative ones with
//    the detections left, of
//        w = IoU(predicted box, detection) + exp(-d^2 / 2)
//            + stack_bonus  (detection from the stack the track last took)
//    over pairs with d^2 <= gate_chi2, or IoU >= min_iou, or the same stack
//    and d^2 <= 4 gate_chi2, d^2 the Mahalanobis distance of the detection's
//    centre from the prediction. A stack follows one master vector, so its
//    id is an identity cue: a detection from a stack may also confirm a new
//    track at once (stack_confirms, off by default).
//  * sort: the SORT baseline (Bewley et al., ICIP 2016): IoU-only
//    assignment (IoU >= sort_min_iou) with a constant-velocity Kalman filter
//    in image coordinates, no camera compensation, tracks dropped after
//    sort_max_age frames without a detection.
// Both: an unmatched detection starts a tentative track (aerostack: unless
// it lies mostly inside a confirmed track's box, birth_overlap), confirmed after
// confirm_hits matched frames (SORT's min_hits); a tentative track that
// misses a frame is dropped; a confirmed track coasts on its prediction up
// to max_coast_s (aerostack) without detection, then ends; aerostack also
// ends a confirmed track that keeps overlapping an older one (a second track
// on one vehicle, duplicate_overlap). Track ids count
// from 1 in the order tracks are confirmed; detections of tentative tracks
// keep id -1. Ended tracks leave the tracker (memory stays bounded).
//
// Velocities are the filter's, camera motion removed (motion over the ground
// in current-image px); ground speed = |v| * gsd * 3.6 km/h, heading in
// degrees clockwise from image up. A finished track's mean speed is its
// filtered path length over its time, measured on the boxes clear of the
// image border (border_margin_px) when they cover half of the track.
#pragma once

#include <deque>
#include <string_view>
#include <vector>

#include "aerostack/geometry/homography.h"
#include "aerostack/io/detections.h"
#include "aerostack/tracking/kalman.h"

namespace aerostack {

class OptionSet;

enum class TrackerKind { kOff, kAerostack, kSort };
std::string_view ToString(TrackerKind k);
bool FromString(std::string_view s, TrackerKind* k);

struct TrackingOptions {
  static constexpr const char* kSection = "tracking";
  TrackerKind tracker = TrackerKind::kAerostack;
  // Matched frames before a track is confirmed and gets an id (SORT's
  // min_hits = 3).
  int confirm_hits = 3;
  // A detection from a stack confirms its new track at once (a stack exists
  // only for a master vector followed over several frames). Off by default
  // [GUESS, README: tracking -- simulated urban / overtake seed 9, 150
  // frames: IDF1 slightly higher without].
  bool stack_confirms = false;
  // How long a confirmed track coasts without detection before it ends, s
  // [GUESS: 0.6 s, a vehicle under a tree or a few missed detections].
  double max_coast_s = 0.6;
  // Gate on the squared Mahalanobis distance of a detection's centre
  // [GUESS: 30, wider than chi-square 2 dof 99.9 % = 13.8, because the
  // detector's boxes of one vehicle jump between scales; README: tracking].
  double gate_chi2 = 30.0;
  // Pairs overlapping at least this much are allowed outside the gate
  // [GUESS: SORT's IoU_min].
  double min_iou = 0.3;
  // An unassigned detection whose intersection with a confirmed track's box
  // covers at least this fraction of the smaller box starts no track: a
  // second box on one vehicle (another scale, a part, the other end of a
  // bus) touches the first one (IoU 0.05, median), while a new vehicle
  // enters at the border or from behind an occluder, next to no tracked
  // one. 0.01 (any overlap) against 0.5: IDF1 0.846 against 0.767 on the
  // simulated urban and overtake seeds 9-10 (docs/measurements.md,
  // tracking). 1 = off.
  double birth_overlap = 0.01;
  // A confirmed track whose box keeps covering at least this fraction of
  // the smaller of its and an older confirmed track's box for duplicate_s
  // ends: both follow one vehicle (the detector's boxes on its front and
  // its rear, or two stacks on it), and they would take its detection in
  // turns, an identity switch each time. Two vehicles' boxes overlap that
  // much only in passing (a crossing, a merge), or when the boxes are
  // much larger than the vehicles. 1 = off [GUESS, tuned on seeds 9-10,
  // docs/measurements.md, tracking].
  double duplicate_overlap = 0.3;
  double duplicate_s = 0.2;
  // ... and only if their centres lie within this many short box sides of
  // each other across the older track's motion (when it moves at >= 1 m/s):
  // a vehicle's front and rear boxes lie along its motion, cars in
  // neighbouring lanes (whose boxes overlap in an oblique view) side by side
  // [GUESS, docs/measurements.md, tracking].
  double duplicate_max_across = 0.5;
  // Weight added when the detection comes from the stack the track last
  // took [GUESS].
  double stack_bonus = 0.5;
  // Process noise: vehicle acceleration, m/s^2. 2 (moderate urban driving;
  // a car brakes at 3-4 m/s^2 at most in normal traffic) against 3: mean
  // IDF1 0.845 against 0.836 on the simulated urban and overtake seeds 9-10,
  // 1.5 / 1 give 0.845 / 0.843 (docs/measurements.md, tracking) [GUESS
  // tuned]. A smoother filter carries a track past the detector's jumps
  // between a vehicle's boxes.
  double accel_sigma_mps2 = 2.0;
  // The SORT baseline's own process noise, m/s^2 (SORT's published noise is
  // in pixels; 3 m/s^2 is brisk urban driving) [GUESS].
  double sort_accel_sigma_mps2 = 3.0;
  // Detection centre noise, px [GUESS: the detector's boxes of one vehicle
  // jump by a few px between scales].
  double position_sigma_px = 3.0;
  // Velocity spread of a new track, km/h [GUESS: urban speeds].
  double initial_speed_sigma_kmh = 50.0;
  // Weight of a new detection's width and height in the track's box
  // (exponential smoothing) [GUESS].
  double size_smoothing = 0.5;
  // The tracks' output (--tracks-only): a confirmed track's boxes are its
  // filtered centre and smoothed size instead of the detector's boxes, as
  // in SORT's output. Simulated urban and overtake seeds 1-3 and UAVDT
  // M0703 / M1303: IDF1 +0.000 to +0.018, HOTA +0.011 to +0.019 against the
  // detector's boxes (docs/measurements.md, tracking). Applied by the
  // tracker whenever on; the commands and the Python module turn it on only
  // for --tracks-only, so that every other output keeps the detector's
  // boxes.
  bool filtered_boxes = true;
  // SORT baseline: minimum IoU of an assignment and frames without
  // detection before a track is dropped (Bewley et al.: 0.3 and 1).
  double sort_min_iou = 0.3;
  int sort_max_age = 1;
  // Frames of trail drawn behind each track in the annotated video.
  int trail_frames = 25;
  // A track's path length (and so its mean speed) sums the filtered centre's
  // steps of at least this long, s: summed frame by frame, the centre's
  // jitter counts as distance and mean speeds read 2-5 % high on the
  // simulator; over 0.5 s a car at 30 km/h moves 4 m, and a chord of a
  // 10 m-radius turn that long is 1 % shorter than its arc [GUESS,
  // docs/measurements.md]. 0 = every hit.
  double path_step_s = 0.5;
  // A box within this many px of the image border is cut by it: while a
  // vehicle enters or leaves the view its box's centre moves at about half
  // its speed (simulated calm seed 1, ground-truth boxes: the mean speeds
  // of the tracks that cross the border read 2.6-4.4 % low). The mean speed
  // is measured on the boxes clear of the border when they span at least
  // half of the track's time [GUESS: 2 px, boxes are clipped to the image
  // and the detector's edges wander by a px or two]. -1: every box counts.
  double border_margin_px = 2.0;

  void DescribeFields(OptionSet* set);
  void Check() const;
  // These options for an output that is the tracks (--tracks-only) or every
  // detection: filtered_boxes applies to the tracks only.
  TrackingOptions ForOutput(bool tracks_only) const {
    TrackingOptions o = *this;
    o.filtered_boxes = filtered_boxes && tracks_only;
    return o;
  }
};

// One frame's camera motion and time, from the pipeline's FrameResult.
struct TrackerFrame {
  int frame = 0;
  double time_s = 0;        // seconds since the first frame
  bool registered = false;  // false: camera motion unknown (ends every track)
  Homography H_curr_from_prev = Homography::eye();
  cv::Size image_size{};  // of the detections' image, px; empty: unknown (no box is cut)
};

// A track that ended (one line of the --tracks file).
struct TrackSummary {
  int id = -1;
  int first_frame = 0, last_frame = 0;  // first and last frame with a detection
  int frames = 0;                       // frames with a detection
  double duration_s = 0;                // time between first and last detection
  // Over the boxes clear of the image border (border_margin_px) when they
  // span at least half of duration_s, else over every box: the filtered
  // centres' path, path_step_s steps, over its time.
  double mean_speed_kmh = 0;
  double max_speed_kmh = 0;  // of the filter, once confirmed
  double path_length_m = 0;  // over the ground: mean_speed_kmh / 3.6 * duration_s
};

// A confirmed track's recent centres in the current image, oldest first.
struct TrackTrail {
  int id = -1;
  std::vector<cv::Point2d> points;
};

class Tracker {
 public:
  // Throws aerostack::Error for invalid options (options.tracker != off).
  Tracker(const TrackingOptions& options, double gsd_m_per_px, double fps);

  // Assigns track ids and track state to *detections (image coordinates of
  // this frame) and appends the tracks that ended to *finished.
  void Update(const TrackerFrame& frame, std::vector<Detection>* detections,
              std::vector<TrackSummary>* finished);
  // End of input: every confirmed track ends.
  void Finish(std::vector<TrackSummary>* finished);

  std::vector<TrackTrail> Trails() const;
  size_t live_tracks() const { return tracks_.size(); }

 private:
  // A path through filtered centres in steps of at least path_step_s.
  struct PathMeter {
    double length_m = 0;   // up to anchor
    cv::Point2d anchor{};  // where the last step ended, current image
    cv::Point2d last{};    // the last centre added, current image
    double anchor_time_s = 0;
    double first_time_s = -1;  // -1: no centre yet
    double last_time_s = 0;
    void Add(cv::Point2d pos, double time_s, double step_s, double gsd_m_per_px);
    void Warp(const Homography& H_curr_from_prev);
    double LengthM(double gsd_m_per_px) const;
    double SpanS() const { return first_time_s < 0 ? 0 : last_time_s - first_time_s; }
  };
  struct Track {
    ConstantVelocityFilter filter;
    double w = 0, h = 0;  // box size, px
    int id = -1;          // -1 while tentative
    int hits = 0;
    int missed_frames = 0;
    int last_stack_id = -1;
    double shadowed_since_s = -1;  // start of the overlap with an older track, s (-1: none)
    int first_frame = 0, last_frame = 0;
    double first_time_s = 0, last_hit_time_s = 0;
    PathMeter path{};          // over every hit
    PathMeter in_view_path{};  // over the hits whose box is clear of the border
    double max_speed_kmh = 0;
    std::deque<cv::Point2d> trail{};
  };
  void EndTrack(const Track& t, std::vector<TrackSummary>* finished) const;
  Box PredictedBox(const Track& t) const;
  // Ends the confirmed tracks that overlapped an older one (duplicate_overlap)
  // for duplicate_s up to time_s.
  void EndDuplicates(double time_s, std::vector<TrackSummary>* finished);

  TrackingOptions options_;
  double gsd_m_per_px_;
  double fps_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  bool have_time_ = false;
  double last_time_s_ = 0;
  int last_frame_ = -1;
  // Per-frame buffers.
  std::vector<double> weights_;
  std::vector<char> allowed_;
  std::vector<Box> boxes_;
  std::vector<char> ended_;
};

}  // namespace aerostack
