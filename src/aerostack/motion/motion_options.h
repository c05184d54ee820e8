// Options of independent motion detection (paper Sec. 3.2; METHOD.md items
// 2.3 and 3): motion vectors from multi-frame residuals of the feature tracks
// after camera-motion compensation, single-linkage clusters on position and
// velocity, and motion ROIs extended along the motion direction.
//
// Speeds are in km/h and distances in metres; they are converted to px/frame
// and px with the ground sample distance g (m/px) and the frame rate f (Hz):
//   v_px_per_frame = v_kmh / 3.6 / f / g,   d_px = d_m / g.
// Values tagged [GUESS] are proposals of METHOD.md that neither the paper nor a
// source fixes.
#pragma once

namespace aerostack {

class OptionSet;

struct MotionOptions {
  static constexpr const char* kSection = "motion";

  // A track is a motion vector if its residual speed is at least this
  // (METHOD.md 2.3: 5 km/h ~ 0.2 px/frame at 0.3 m/px and 25 Hz) [GUESS]...
  double min_speed_kmh = 5.0;
  // ...and at most this; faster residuals are tracking errors [GUESS].
  double max_speed_kmh = 250.0;
  // ...and it has been tracked for at least this many frames (METHOD.md 2.3:
  // n_min = 5) [GUESS, measured]. A short minimum gives a vehicle vectors soon
  // after its corners are found, which matters for vehicles entering the view
  // and for small cars whose few corners are often lost and found again. The
  // residual is still taken over up to residual_frames frames once the track
  // is that long. 2 raises motion recall over METHOD.md's 5 at the same
  // spurious clusters per frame (bench/motion_accuracy_bench.cc,
  // docs/measurements.md).
  int min_track_frames = 2;
  // The residual velocity is measured over the last min(track length, this)
  // frames through chained homographies; a longer baseline divides the
  // tracking noise so that 0.2 px/frame stays well above it [GUESS]. Must be
  // below registration.history_frames.
  int residual_frames = 10;
  // Velocity consistency: with a residual baseline of n >= 4 frames, the
  // residual velocities over its older and its newer half must differ by at
  // most this fraction of the residual speed (0 disables the check). A
  // vehicle moves steadily over 0.4 s; features that slide along an edge
  // (aperture problem) or drift with the tracking error mostly do not.
  // 1.0 [GUESS]: removes most spurious clusters for little recall; 0.5
  // removes more but costs recall (docs/measurements.md).
  double max_velocity_inconsistency = 1.0;
  // Parallax is not motion (plane + parallax): seen from a translating
  // camera, a point h metres above the ground plane, at distance Z from the
  // camera, keeps a residual after the ground homography of
  // gamma = h / (Z - h) times the ground's own image motion over the same
  // frames, and in the same direction (both point away from the epipole).
  // A vehicle's residual is its own velocity, in any direction. A track
  // whose residual lies within parallax_angle_deg of the ground's motion at
  // its start point and is at most gamma_max times as long is taken for
  // static 3D structure (walls, roofs, poles, trees) and is no motion
  // vector. gamma_max = min(1, H / (Z - H)), H = parallax_height_m and Z
  // the camera's altitude, focal x GSD, with a focal length of
  // parallax_focal_widths image widths (0.7: a 71-degree horizontal field of
  // view, as on common camera drones; Z = 269 m for a 1280 px image at 0.3
  // m/px, where gamma_max is 0.13). What it costs: a vehicle driving
  // against the camera's travel, within the angle, slower than gamma_max
  // times the ground's image speed, is lost too. [GUESS: 15 degrees,
  // structures up to 30 m; docs/measurements.md, parallax]. 0 = off.
  // The test acts in frames where at least parallax_min_vectors residuals
  // pass it: static structure seen with parallax gives hundreds (a
  // building's walls and roof), while on flat simulated clips the vehicles
  // that happen to pass it (slow cars driving against the camera's travel)
  // were at most 27 in a frame (urban seed 4); acting on fewer cost calm
  // seed 1 0.022 f [GUESS, measured].
  int parallax_min_vectors = 50;
  double parallax_angle_deg = 15.0;
  double parallax_height_m = 30.0;
  double parallax_focal_widths = 0.7;

  // Single linkage (METHOD.md 3): vectors i and j are linked iff
  // |p_i - p_j| <= cluster_distance_m / g and
  // |v_i - v_j| <= cluster_speed_kmh / 3.6 / f / g.
  // 2.5 m is about half a car length; 15 km/h exceeds the 10 km/h relative
  // speed at which the paper's Fig. 5 still merged two cars [GUESS].
  double cluster_distance_m = 2.5;
  double cluster_speed_kmh = 15.0;
  // Along their common direction, linked vectors may be up to this far apart
  // (an ellipse with semi-axes cluster_length_m along and cluster_distance_m
  // across the motion; clustering.h). cluster_distance_m = isotropic, as in
  // METHOD.md. 5 m, a car length [GUESS]: with 2.5 m a bus came out as
  // three 3-vector clusters that outlier removal dropped; 7 m merges more
  // vehicles for no recall (docs/measurements.md).
  double cluster_length_m = 5.0;
  // Clusters need at least this many vectors (METHOD.md 3; the paper needs
  // 2 for the stack alignment, masters have 3..50).
  int min_cluster_members = 3;
  // With registration's dense corner pass on: the motion vectors of linkage
  // components of at most this many vectors are the hints for denser corners
  // in the next frame (0 = all vectors) [GUESS: all vectors gave the highest
  // motion recall, docs/measurements.md].
  int dense_hint_max_vectors = 0;
  // Padding of the cluster's axis-aligned box, px (METHOD.md 3) [GUESS].
  double box_padding_px = 2.0;
  // Motion ROI: the cluster's oriented box extended by this much forward and
  // backward (0.5 L_veh, L_veh ~ 5 m) and to each side (0.25 W_veh, W_veh ~
  // 2 m), metres (METHOD.md 3) [GUESS].
  double roi_extend_length_m = 2.5;
  double roi_extend_width_m = 0.5;
  // Weight of the cluster direction in each member's direction (circular
  // blend; 1 = the cluster's direction, METHOD.md 7.3) [GUESS].
  double direction_smoothing = 1.0;

  void DescribeFields(OptionSet* set);
  void Check() const;
};

}  // namespace aerostack
