// Ground speeds and image speeds: with ground sampling distance g (m/px)
// and frame rate f (Hz),
//   v_px_per_frame = v_kmh / 3.6 / f / g,   v_kmh = v_px_per_frame * g * f * 3.6.
// The one place for this conversion (options are given in km/h, the stages
// work in px/frame).
#pragma once

namespace aerostack {

// px/frame per km/h: multiply a speed in km/h by this.
inline double PxPerFramePerKmh(double gsd_m_per_px, double fps) {
  return 1.0 / 3.6 / fps / gsd_m_per_px;
}

// km/h per px/frame: multiply a speed in px/frame by this.
inline double KmhPerPxPerFrame(double gsd_m_per_px, double fps) { return gsd_m_per_px * fps * 3.6; }

}  // namespace aerostack
