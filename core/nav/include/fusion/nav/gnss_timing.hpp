#pragma once
// Time alignment of a GNSS receiver against an IMU, measured from a recording of a moving vehicle
// (`fusion timing LOG`): what no datasheet states and what a filter cannot be told too precisely.
// At 12 m/s, 0.1 s of stamp error is 1.2 m of position; a receiver whose velocity lags its own
// position (a velocity filter inside it) pulls an INS that trusts both towards two places at once.
//
// Two lags, each found by a search over candidate shifts and a parabola through the best three:
//
// - velocity_lag_s: the receiver's velocity stamped t + lag equals the derivative of its own
//   positions at t (central differences of consecutive fixes). Positive: the velocity is late.
//   The ins_filter compensates it with `gnss_velocity_delay_s`.
// - imu_offset_s: the IMU sample stamped t + offset saw the motion of the fixes' positions at t.
//   The motion compared is the turn rate: the change of course over ground between two fixes
//   (from position differences, so the velocity's own lag does not enter) against the integral of
//   the gyro about the vertical. The vertical is the mean specific force's direction over the whole
//   recording, so neither the mounting nor the attitude is needed; the fit has a scale and an
//   offset (the gyro's vertical bias) besides the shift. Positive: the IMU stamps are late, add
//   -offset to the IMU driver's `time_offset_s` (or +offset to the GNSS driver's).
//
// Each fit reports its RMS residual at zero shift and at the best one, its sample count, and is
// invalid, with the reason, when the recording does not determine it (too few moving fixes,
// no turns, the best shift at the edge of the searched span). Pure: no I/O, no DDS.

#include <cstdint>
#include <string>
#include <vector>

#include "fusion/nav/rotation.hpp"

namespace fusion::nav {

struct TimingImuSample {
  int64_t t_ns = 0;
  Vec3 w_ib_b = Vec3::Zero();  // rad/s, sensor or body frame (any: the vertical is measured)
  Vec3 f_b = Vec3::Zero();     // m/s^2, same frame
};

struct TimingFix {
  int64_t t_ns = 0;
  Vec3 p_ned_m = Vec3::Zero();    // position in a local NED frame (any fixed origin)
  Vec3 v_ned_mps = Vec3::Zero();  // the receiver's velocity (NED); NaN when the fix has none
};

struct GnssTimingConfig {
  double search_s = 0.4;       // shifts searched in [-search_s, +search_s]
  double step_s = 0.005;       // grid step of the search
  double max_fix_gap_s = 0.6;  // fixes further apart do not form a difference
  double min_speed_mps = 3;    // course (and velocity lag) only from fixes this fast
  double course_span_s = 1.0;  // course change measured over about this span
  int min_samples = 50;        // a fit with fewer usable differences is invalid
  double min_turn_rad = 3.0;   // the course changes used must add up to this (about 170 deg)
};

struct TimingFit {
  bool valid = false;
  std::string why;         // when invalid: what the recording lacks
  double lag_s = 0;        // the best shift (see the header's sign conventions)
  double rms_at_zero = 0;  // residual RMS without a shift (m/s for velocity, rad for course)
  double rms_at_lag = 0;   // with the best shift
  double curvature = 0;    // of the residual's mean square at the best shift (per s^2)
  int samples = 0;
};

struct GnssTimingResult {
  TimingFit velocity_lag;               // receiver velocity against its positions
  TimingFit imu_offset;                 // IMU against the receiver's positions
  double gyro_vertical_bias_radps = 0;  // at the best shift: gyro about the vertical minus truth
  double gyro_vertical_scale = 1;       // course rate / gyro rate (1 + scale-factor error)
  double turn_used_rad = 0;             // sum of |course change| over the differences used
};

/// Both lags from fixes and IMU samples in stamp order (each strictly increasing).
GnssTimingResult estimateGnssTiming(const std::vector<TimingImuSample>& imu,
                                    const std::vector<TimingFix>& fixes,
                                    const GnssTimingConfig& config = {});

}  // namespace fusion::nav
