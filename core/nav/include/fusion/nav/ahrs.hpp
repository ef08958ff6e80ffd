#pragma once
// Attitude and heading reference system: gyro-propagated attitude corrected by the accelerometer
// (tilt) and the magnetometer (heading only), with gyro bias estimation, acceleration and
// magnetic-disturbance rejection and recovery. Rate-independent: every gain is a time constant
// in seconds, every threshold carries its unit in its name.
//
// Conventions: body FRD, navigation NED, q_nb (rotation.hpp). At rest the accelerometer measures
// f_b = R_bn (0, 0, -g), i.e. g times the body's "up" direction.
//
// Structure (a complementary filter whose gain never drops below a Kalman gain):
// - IMU sample (dt since the last): q <- q (x) exp((w - b) dt + K_t e), where e is the small
//   rotation that turns the predicted up direction onto the measured one (|e| = their angle) and
//   K_t = max(dt / tilt_time_constant_s, P_t / (P_t + R_t)). With the Kalman term, the first
//   samples after start average the accelerometer (gain 1/2, 1/3, ...) and a recovery after a
//   long rejection (grown P_t) re-levels quickly; in steady state the time constant rules.
// - Magnetometer sample: the field in NED (m_n = R_nb m_b) gives the heading innovation
//   nu = azimuth(m_n) - declination; the attitude turns about the navigation down axis by
//   -K_h nu (the tilt is never touched by the magnetometer), K_h = max(dt_mag /
//   heading_time_constant_s, P_h / (P_h + R_h)), R_h = (mag_noise_uT / B_horizontal)^2.
// - Variances, per tilt axis and for the heading, in two parts. (1) P (white noise and hold
//   drift): a fixed-gain update gives P <- (1-K)^2 P + K^2 R (exact for independent errors);
//   between corrections P grows by gyro_noise^2 dt + 2 Pb t dt (t: time since the last
//   correction): a random walk plus a residual bias's drift (sigma = sigma_b t over a hold of t).
//   The Kalman floor of the gain uses P alone. (2) Pb, the residual gyro bias variance: it
//   starts at gyro_bias_initial_std_radps^2, decays towards gyro_bias_std_radps^2 with
//   bias_time_constant_s while corrections are used, and is at that floor at rest. A filter with
//   time constant tau lags a bias error b by b tau, so the published variance is
//   P + Pb tau^2 (this lag dominates on a moving body whose bias is not yet learnt); the heading
//   variance also adds tan^2(inclination) times the tilt variance: a tilt error about the
//   horizontal axis normal to the field turns into heading when the field is levelled.
// - Gyro bias: an integral of the corrections (b -= e / (tau tau_b), so the bias converges in
//   about bias_time_constant_s), and at rest: the first time the mean rate of the still run, later
//   a low-pass of the raw rate with stationary_bias_time_constant_s. At rest means, for
//   stationary_time_s: the rate (low-passed over 0.25 s) within stationary_rate_radps of where it
//   was when the run began and below max_bias_radps, |f| near g, and the body-frame field direction
//   turned by less than stationary_rate_radps * stationary_time_s (so a slow steady turn is not
//   taken for a bias; in 6-axis mode a steady turn slower than max_bias_radps about the vertical
//   can be).
// - Acceleration rejection: a sample whose | |f| - g | exceeds accel_magnitude_tolerance_mps2 or
//   whose angle to the predicted up exceeds max(accel_rejection_rad, 3 sqrt(P_t + R_t)) is not
//   used. After accel_recovery_s of continuous rejection, samples with | |f| - g | below
//   accel_recovery_tolerance_mps2 are used again whatever their angle, with the squared angle
//   as the tilt variance (so a gain near 1), until one is inside the gate: a tilt that drifted
//   while the accelerometer was refused recovers within a few samples. (A sustained
//   horizontal acceleration a changes |f| by about a^2 / 2g: the default 0.2 m/s^2 keeps one
//   above 2 m/s^2 out for as long as it lasts; below 1.7 m/s^2 it is inside the 10-deg gate.)
// - Magnetic rejection: the field is *disturbed* when its magnitude is off the reference by more
//   than field_magnitude_tolerance_fraction or its inclination by more than
//   field_inclination_tolerance_rad; the heading is then held on the gyros for as long as it
//   lasts (P_h grows). The reference is given (field_reference_uT, inclination_reference_rad) or
//   learnt as the mean over the first field_learning_s of magnetometer samples after the start.
//   A clean field whose innovation exceeds max(mag_rejection_rad, 3 sqrt(P_h + R_h)) is not
//   used either; if that lasts mag_recovery_s (the gyro heading drifted, the field is fine), the
//   heading is reset to the magnetometer's.
//
// Pure: no DDS, no I/O, no allocation. Samples must come in stamp order.

#include <cstdint>

#include "fusion/nav/magnetic_disturbance.hpp"
#include "fusion/nav/rotation.hpp"

namespace fusion::nav {

struct AhrsConfig {  // SI throughout (the component's parameters keep degrees and convert)
  double tilt_time_constant_s = 2.0;     // accelerometer correction, steady state
  double heading_time_constant_s = 4.0;  // magnetometer correction, steady state
  double bias_time_constant_s = 20.0;    // gyro bias from the corrections
  double declination_rad = 0;            // east positive: true = magnetic + declination
  bool use_magnetometer = true;          // false: 6-axis (heading from the gyros only)
  double gravity_mps2 = 9.80665;
  double accel_rejection_rad = 10 * kDegToRad;  // angle between measured and predicted up
  double accel_magnitude_tolerance_mps2 = 1.0;  // | |f| - g |
  double accel_recovery_s = 5;
  double accel_recovery_tolerance_mps2 = 0.2;  // | |f| - g | for a sample to end a rejection
  double mag_rejection_rad = 10 * kDegToRad;   // heading innovation of a clean field
  double mag_recovery_s = 5;
  double field_reference_uT = 0;         // 0: learnt over field_learning_s
  double inclination_reference_rad = 0;  // used when field_reference_uT > 0
  double field_learning_s = 2;
  double field_magnitude_tolerance_fraction = 0.1;  // of the reference's magnitude
  double field_inclination_tolerance_rad = 5 * kDegToRad;
  double stationary_rate_radps = 2 * kDegToRad;  // |w - b| below this (and |f| near g): at rest
  double stationary_time_s = 2;                  // at rest this long: the bias follows the rate
  double stationary_bias_time_constant_s = 4;
  double max_bias_radps = 10 * kDegToRad;  // the bias estimate is clipped to this per axis
  // Noise, for the variances and the Kalman-gain floor:
  double gyro_noise_radps_per_rthz = 0.01 * kDegToRad;   // angle random walk, rad/s/sqrt(Hz)
  double gyro_bias_initial_std_radps = 0.5 * kDegToRad;  // before any estimation
  double gyro_bias_std_radps = 0.05 * kDegToRad;         // its floor: bias instability
  double accel_noise_mps2 = 0.05;                        // per sample, incl. vibration
  double mag_noise_uT = 0.5;                             // per sample
  double initial_heading_rad = 0;                        // 6-axis mode's heading at the start
};

/// Why a sample was not used (or how it was used), for counters.
enum class AhrsEvent {
  kUsed,
  kNotInitialized,  // waiting for a first usable accelerometer (and magnetometer) sample
  kNonFinite,
  kAccelMagnitude,  // | |f| - g | too large
  kAccelAngle,      // off the predicted up
  kAccelRecovered,  // used after accel_recovery_s of rejections
  kFieldLearning,   // used, and the field reference is being learnt
  kFieldDisturbed,  // magnitude or inclination off the reference: heading held
  kMagInnovation,   // clean field, innovation too large
  kMagRecovered,    // heading reset to the magnetometer after mag_recovery_s
  kMagIgnored,      // 6-axis mode
};

struct AhrsState {
  Quat q_nb = Quat::Identity();
  Vec3 gyro_bias_radps = Vec3::Zero();
  double gyro_bias_std_radps =
      0;                          // the residual bias's sigma (the larger of tilt and heading axes)
  double tilt_variance_rad2 = 0;  // per axis
  double heading_variance_rad2 = 0;          // including the tilt's share (see the header)
  double field_uT = 0, inclination_rad = 0;  // the reference (learnt or given)
  bool tilt_known = false;                   // a first accelerometer sample was usable
  bool initialized = false;  // attitude known (tilt and, with a magnetometer, heading)
  bool accel_rejected = false, field_disturbed = false, stationary = false;
};

class Ahrs {
 public:
  explicit Ahrs(const AhrsConfig& config = {});
  void reset();

  /// One IMU sample: body rate (rad/s) and specific force (m/s^2) at t_ns.
  AhrsEvent updateImu(int64_t t_ns, const Vec3& gyro_radps, const Vec3& accel_mps2);
  /// One magnetometer sample (any unit, consistent with field_reference_uT and mag_noise_uT).
  AhrsEvent updateMag(int64_t t_ns, const Vec3& field_uT);

  const AhrsState& state() const { return state_; }
  const AhrsConfig& config() const { return cfg_; }
  /// True heading, roll and pitch (ZYX) of the current attitude.
  EulerZYX euler() const { return eulerFromQuaternion(state_.q_nb); }

 private:
  void setReference(double field, double inclination_rad);
  void initializeTilt(const Vec3& up_b, double norm);
  void grow(double dt, double since_tilt, double since_heading);
  void publishVariances();
  double headingMeasurementVariance(double b_horizontal) const;

  AhrsConfig cfg_;
  AhrsState state_;
  // Derived constants.
  double q_arw_ = 0, pb_floor_ = 0, r_tilt_ = 0, accel_gate_ = 0, cos_accel_gate_ = 1,
         tan2_inclination_ = 0, cos_still_turn_ = 1, mag_gate_ = 0, max_bias_ = 0,
         stationary_rate_ = 0;
  double tilt_tc2_ = 0, heading_tc2_ = 0;  // squared time constants
  double tilt_rate_ = 0, heading_rate_ = 0, stationary_bias_rate_ = 0, tilt_window_rate_ = 0,
         tilt_attack_rate_ = 0, bias_decay_rate_ = 0, tilt_integral_rate_ = 0,
         heading_integral_rate_ = 0;  // 1 / s: per-sample gains are dt times these
  double cos_declination_ = 1, sin_declination_ = 0;
  // Filter state.
  double p_tilt_ = 0, p_heading_ = 0;  // white-noise and hold-drift parts
  // The tilt corrections, summed in the navigation frame (north, east), their mean over the last
  // kTiltWindowTimeConstants, and the variance of the one about the other: how far the tilt really
  // moves under the accelerometer's pull (covariance matching; Ahrs::updateImu).
  Eigen::Vector2d tilt_corrections_n_ = Eigen::Vector2d::Zero(),
                  tilt_corrections_mean_n_ = Eigen::Vector2d::Zero(),
                  tilt_corrections_mean2_n_ = Eigen::Vector2d::Zero();
  double tilt_matched_var_ = 0;
  double pb_tilt_ = 0, pb_heading_ = 0;  // residual gyro bias variance, (rad/s)^2
  double published_pb_ = -1;             // the larger of them, as state_.gyro_bias_std_radps
  int64_t last_imu_ns_ = 0, last_mag_ns_ = 0, last_tilt_fix_ns_ = 0, last_heading_fix_ns_ = 0;
  int64_t accel_rejected_since_ns_ = -1, mag_innovation_since_ns_ = -1, still_since_ns_ = -1;
  bool tilt_recovering_ = false;
  bool have_imu_ = false, have_tilt_ = false, have_heading_ = false;
  MagneticDisturbance field_test_;  // the field reference, given or learnt, and its tolerances
  Vec3 w_lp_ = Vec3::Zero(), w_anchor_ = Vec3::Zero(), m_anchor_ = Vec3::Zero();
  Vec3 w_sum_ = Vec3::Zero();
  long w_n_ = 0;
  bool m_anchor_valid_ = false, bias_from_rest_ = false;
};

}  // namespace fusion::nav
