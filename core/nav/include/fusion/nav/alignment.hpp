#pragma once
// Initial alignment of a strapdown INS: the first attitude, velocity, position and gyro bias from
// the IMU stream, the GNSS fixes and the magnetometer, for a vehicle at rest or already moving.
//
// Stillness is judged on blocks of `block_s` of IMU data, not per sample, so that an idling
// engine's vibration (per-sample rates of several deg/s, means below 0.2 deg/s on a real car)
// does not hide a parked vehicle: a block is still when its mean angular rate and the mean
// specific force's offset from gravity are small, its spread (vibration) is below generous
// bounds, and no GNSS fix during it shows a horizontal speed above `moving_speed_mps` (an IMU
// cannot tell rest from constant velocity). Consecutive still blocks form a still run.
//
// Heading sources:
// - kMagnetometer / kGiven: aligns at rest, at the sample with which a still run (its closed
//   still blocks and the open block, still so far) lasts `still_s`, once a position is
//   known (first fix, or setPosition): roll and pitch from the run's mean specific force, heading
//   from the tilt-compensated mean magnetometer (or the given one), gyro bias = mean rate minus
//   the Earth's rate.
// - kGnssCourse (a ground vehicle without magnetometer, moving forward): aligns at the first fix
//   with horizontal speed >= `course_speed_mps`, heading = course over ground, velocity and
//   position from the fix (lever arm removed). Roll and pitch come from whichever is more certain:
//   (a) the last still run's tilt carried to now by the gyros (minus that run's mean rate), its
//   sigma growing by `carried_tilt_growth_radps` per second since the run ended, or (b) in motion:
//   the mean specific force over the last ~`block_s` against the GNSS acceleration over the same
//   interval (TRIAD with the velocity direction as the body's forward axis), sigma from the fixes'
//   velocity sigma. Heading sigma: the course's own (velocity sigma / speed).
//
// Pure: no DDS, no I/O. Samples must come in stamp order (the synchronizer's stream).

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "fusion/nav/compass.hpp"
#include "fusion/nav/strapdown.hpp"
#include "fusion/nav/wgs84.hpp"

namespace fusion::nav {

enum class HeadingSource { kMagnetometer, kGiven, kGnssCourse };

struct AlignmentConfig {
  HeadingSource heading_source = HeadingSource::kMagnetometer;
  double given_heading_rad = 0;             // kGiven
  double declination_rad = 0;               // kMagnetometer: true = magnetic + declination
  double still_s = 10;                      // at rest: a still run this long aligns
  double block_s = 1;                       // stillness is judged per block of IMU data this long
  double still_max_mean_rate_radps = 0.02;  // |mean angular rate| of a still block
  double still_max_gravity_offset_mps2 = 0.3;  // | |mean specific force| - g | of a still block
  double still_max_accel_spread_mps2 = 3.0;    // RMS of f about its block mean (vibration)
  double still_max_rate_spread_radps = 0.5;    // RMS of w about its block mean (vibration)
  double moving_speed_mps = 0.5;               // a fix faster than this: not still
  double course_speed_mps = 1.0;               // kGnssCourse: align at a fix this fast
  double carried_tilt_growth_radps = 1e-4;     // sigma growth of a gyro-carried tilt
  double tilt_sigma_rad = 0.02;                // at rest / carried at age 0
  double heading_sigma_rad = 0.2;              // kGiven / kMagnetometer; floor for the course
  Vec3 lever_arm_b = Vec3::Zero();             // GNSS antenna in the body frame, m
};

struct AlignmentResult {
  int64_t t_ns = 0;
  bool at_imu_sample = true;  // aligned at the time of the IMU sample just added (rest) or a fix's
  InsState state;             // position of the IMU (the antenna minus the lever arm)
  Vec3 gyro_bias = Vec3::Zero();
  double tilt_sigma_rad = 0, heading_sigma_rad = 0;
  std::optional<CompassSolution> mag;  // kMagnetometer: the solution the heading came from
  std::string how;                     // one line for the log
};

class Alignment {
 public:
  explicit Alignment(const AlignmentConfig& c);

  /// A known position (configuration) instead of the first fix.
  void setPosition(const wgs84::Geodetic& p);
  /// Each returns true when this sample completed the alignment (result() is then valid; later
  /// samples are ignored). v_n may be non-finite (a fix without velocity).
  bool addImu(int64_t t_ns, const InertialSample& s);
  bool addGnss(int64_t t_ns, const wgs84::Geodetic& antenna, const Vec3& v_n,
               const Mat3& velocity_cov);
  bool addMag(int64_t t_ns, const Vec3& m_b);

  bool done() const { return result_.has_value(); }
  const AlignmentResult& result() const { return *result_; }

  /// Why not aligned yet, in a sentence naming the parameter to look at.
  std::string whyNot() const;
  int64_t stillBlocks() const { return still_blocks_; }

 private:
  struct Sums {
    Vec3 f = Vec3::Zero(), w = Vec3::Zero(), ff = Vec3::Zero(), ww = Vec3::Zero();
    Vec3 m = Vec3::Zero();
    int64_t n = 0, n_mag = 0;
  };
  struct Fix {
    int64_t t;
    Vec3 v;
    double var_h;  // horizontal velocity variance (mean of N and E)
    Vec3 S;        // cumulative integral of f in the origin frame at t
    Quat q;        // cumulative body rotation (origin <- body) at t
  };
  void closeBlock();
  bool isStill(const Sums& b) const;
  bool alignAtRest(const Sums& run, int64_t start, int64_t end);
  bool alignOnCourse(int64_t t, const wgs84::Geodetic& antenna, const Vec3& v_n, double var_h);
  double gravity() const;
  void finish(AlignmentResult r, const wgs84::Geodetic& antenna);

  AlignmentConfig c_;
  std::optional<AlignmentResult> result_;
  std::optional<wgs84::Geodetic> pos_;
  // The open block, and the still run (closed still blocks only).
  Sums block_, run_;
  int64_t block_start_ = -1, run_start_ = -1, run_end_ = -1, last_imu_t_ = -1;
  bool block_moving_gnss_ = false;
  double longest_run_s_ = 0;
  int64_t moving_blocks_ = 0, still_blocks_ = 0, vibration_blocks_ = 0;
  // The last still run (for a course alignment): its mean specific force and rate, its end.
  bool have_still_ = false;
  Vec3 still_f_ = Vec3::Zero(), still_w_ = Vec3::Zero();
  int64_t still_end_ = -1;
  Quat carry_ = Quat::Identity();      // body rotation since the last still run (closed blocks)
  Quat block_rot_ = Quat::Identity();  // body rotation within the open block
  // In-motion tilt: the cumulative rotation and specific-force integral since the first sample.
  Quat q_acc_ = Quat::Identity();
  Vec3 S_ = Vec3::Zero();
  InertialSample prev_;
  std::deque<Fix> fixes_;
  bool seen_fix_ = false, seen_mag_ = false;
  double fastest_fix_mps_ = 0;
};

}  // namespace fusion::nav
