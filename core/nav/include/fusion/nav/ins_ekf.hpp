#pragma once
// Error-state extended Kalman filter around the strapdown INS (strapdown.hpp): the aided INS of
// the local filters and of the centralized baseline.
//
// Error state (true minus estimate), 15: position error in NED metres (0..2), velocity error
// (3..5), attitude error psi in NED (6..8, the true attitude is (I + [psi x]) C_nb_hat), gyro
// bias error (9..11) and accelerometer bias error (12..14). The IMU output is corrected with the
// bias estimates: w = w~ - b_g, f = f~ - b_a. Linearized dynamics (Groves ch. 14, psi-angle form):
//   dp'   = dv
//   dv'   = -[f_n x] psi - (2 w_ie + w_en) x dv - C_nb db_a
//   psi'  = -[w_in x] psi - C_nb db_g
//   db'   = -db / tau + w_b            (tau = infinity: random walk)
// Process noise from the IMU's noise parameters: velocity random walk N_a^2, angle random walk
// N_g^2, bias random walks K^2 (+ Gauss-Markov 2 sigma^2 / tau), all times 1/beta (Carlson's
// information sharing: a local filter given a share beta of the information inflates its own
// noise and initial covariance by 1/beta). Phi = I + F dt, P <- Phi P Phi' + Qd (computed on
// F's non-zero blocks), Qd = G Q G' dt plus the position terms of the velocity noise.
// After every accepted update the error is fed back into the nominal state and reset to zero.
//
// Updates, each gated by NIS against a chi-square quantile (`gate_probability`, default 0.9999:
// 21.1 for 3 dof, 15.1 for 1 dof): GNSS position with lever arm, GNSS velocity, heading (from a
// compass), and the non-holonomic constraint of a ground vehicle (no sideways, no vertical
// motion in the body frame) that keeps an INS without GNSS from diverging. Reset rule: after
// `max_consecutive_rejections` rejections in a row of one measurement kind, the affected states get
// their initial covariance back, at least as large as the innovation (position and velocity for
// GNSS, heading for the compass), and the next measurement is taken ungated, so a persistent offset
// (a jump that stays) is followed instead of being rejected forever. Headings have their own,
// longer count (`heading_rejections_to_reset`): a compass that disagrees with the gyro-propagated
// heading is much more likely disturbed (a new hard iron) than the heading wrong, and following
// it corrupts the filter (measured on tests/launch/faults.yaml).

#include <cstdint>

#include "fusion/estimation/kalman.hpp"
#include "fusion/nav/strapdown.hpp"

namespace fusion::nav {

/// The error state's layout, shared by the EKF, the federated fusion, the recorder's NavState
/// covariance and `fusion evaluate`: position (NED, m), velocity (NED, m/s), attitude (rotation
/// vector psi with C_nb = (I + [psi x]) C_hat, rad), gyro bias (rad/s), accelerometer bias
/// (m/s^2); 3 each. The first kNavStates (position, velocity, attitude) are what a NavState's
/// covariance carries.
namespace error_state {
inline constexpr int kPosition = 0, kVelocity = 3, kAttitude = 6, kGyroBias = 9, kAccelBias = 12;
inline constexpr int kNavStates = 9;
}  // namespace error_state

using estimation::Mat;
using estimation::Status;
using estimation::Vec;

struct InsNoise {
  double gyro_noise_density = 8.7e-5;               // N_g, rad/s/sqrt(Hz)
  double accel_noise_density = 6e-4;                // N_a, m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = 1e-6;              // K_g, rad/s^2/sqrt(Hz)
  double accel_bias_random_walk = 1e-5;             // K_a, m/s^3/sqrt(Hz)
  double gyro_bias_sigma = 0, gyro_bias_tau_s = 0;  // Gauss-Markov part (0: none)
  double accel_bias_sigma = 0, accel_bias_tau_s = 0;
};

struct InsInitialSigma {
  double position_m = 5, velocity_mps = 0.5, tilt_rad = 0.02, heading_rad = 0.2;
  double gyro_bias_radps = 1e-3, accel_bias_mps2 = 0.05;
};

/// Receiver clock of a tightly coupled GNSS (two extra states beside the 15, off until enabled):
/// bias b (m: c times the clock offset) and drift d (m/s), b' = d + w_phi, d' = w_f, with the
/// white phase and white frequency-rate spectral densities below (Groves 14.2.7: a TCXO about
/// S_phi 0.01 m^2/s, S_f 0.04 m^2/s^3).
struct ReceiverClockNoise {
  double phase_psd_m2ps = 0.01;
  double frequency_psd_m2ps3 = 0.04;
};

struct InsEkfConfig {
  InsNoise noise;
  InsInitialSigma initial;
  double beta = 1.0;                 // information-sharing factor, (0, 1]
  double gate_probability = 0.9999;  // chi-square gate; 1 = no gate
  int max_consecutive_rejections = 10;
  int heading_rejections_to_reset = 3000;  // 60 s of a 50 Hz magnetometer
  Vec3 lever_arm_b = Vec3::Zero();         // GNSS antenna in the body frame, m
};

struct MeasurementResult {
  Status status = Status::kOk;
  double nis = 0;
  int dof = 0;
  bool accepted = false;
  bool reset = false;  // the reset rule re-centred the filter on this measurement
  double faded = 0;    // re-acquisition: the covariance was scaled by this first (0: not)
};

class InsEkf {
 public:
  static constexpr int N = 15;
  using Cov = Mat<N, N>;
  explicit InsEkf(const InsEkfConfig& config);

  /// Starts from a state (biases included) with the configured initial covariance / beta.
  void initialize(const InsState& state, const Vec3& gyro_bias, const Vec3& accel_bias);
  /// The same with these initial standard deviations (an alignment that knows its own, / beta).
  void initialize(const InsState& state, const Vec3& gyro_bias, const Vec3& accel_bias,
                  const InsInitialSigma& sigma);
  bool initialized() const { return initialized_; }

  /// Propagates from IMU sample a to b (raw: bias correction is applied here); dt > 0.
  Status predict(const InertialSample& a, const InertialSample& b, double dt_s);

  /// GNSS antenna position (geodetic) with its NED covariance.
  MeasurementResult updatePosition(const wgs84::Geodetic& antenna, const Mat<3, 3>& R);
  /// GNSS antenna velocity (NED) with its covariance (lever-arm rotation included).
  MeasurementResult updateVelocity(const Vec3& v_n, const Mat<3, 3>& R);
  /// True heading (rad, clockwise from north) with its variance, from a sensor whose heading
  /// does not depend on this filter's attitude (a dual-antenna GNSS, an external AHRS).
  MeasurementResult updateHeading(double heading_rad, double variance_rad2);
  /// True heading from a magnetometer sample levelled with this filter's own roll and pitch
  /// (nav::headingFromTilt), with the reference Earth field in NED (field_n, any unit: the
  /// undisturbed field's magnitude, inclination and declination, never the sample itself
  /// rotated by the state, see ins_ekf.cpp). The filter's tilt error enters such a heading
  /// through the field's vertical component (tan(inclination) ~ 2 at 63 deg): that is in the
  /// Jacobian. kRankDeficient when the horizontal field is too weak.
  MeasurementResult updateMagneticHeading(double heading_rad, double variance_rad2,
                                          const Vec3& field_n);
  /// Arms re-acquisition for the next position update (call when the position aiding returns
  /// after an outage): if its innovation fails the gate, the whole covariance is scaled by
  /// lambda = NIS / dof (>= 1) and the fix is fused, instead of rejecting fixes until the reset
  /// rule. A dead-reckoned covariance that did not grow with the drift is the likely cause of such
  /// a rejection, one outlier on re-acquisition the unlikely one.
  void armReacquisition() { reacquiring_ = true; }
  /// How many re-acquisitions scaled the covariance.
  int64_t fadings() const { return fadings_; }

  /// Tightly coupled GNSS: switches the receiver clock states on (bias, drift and their standard
  /// deviations; no correlation with the 15). Again later: a receiver clock jump, the clock
  /// re-started, its correlations dropped.
  void setReceiverClock(double bias_m, double drift_mps, double bias_sigma_m,
                        double drift_sigma_mps, const ReceiverClockNoise& noise);
  bool receiverClockEnabled() const { return clock_on_; }
  const Vec<2>& receiverClock() const { return clk_; }
  const Mat<2, 2>& receiverClockCovariance() const { return P_cc_; }
  /// Cross-covariance of the 15 states with the clock's (15 x 2).
  /// One scalar measurement on the 15 states and the receiver clock (a pseudorange or a range
  /// rate): innovation y = z - h(x), row h over the 15, h_clock over (bias, drift), variance r.
  /// Gated with 1 dof like the others; the reset rule counts these in a row of their own and, at
  /// its limit, gives position, velocity and the clock their initial uncertainty back before an
  /// ungated update. kNotInitialized without setReceiverClock.
  /// reacquire: if the gate refuses it, the whole covariance (the clock's too) is scaled by
  /// lambda = NIS (>= 1) and the measurement fused, as armReacquisition() does for a position.
  MeasurementResult updateWithReceiverClock(double y, const Vec<N>& h, const Vec<2>& h_clock,
                                            double r, bool reacquire = false);

  /// Non-holonomic constraint of a ground vehicle: no lateral and no vertical velocity in the
  /// body frame (v_b,y = v_b,z = 0), each with standard deviation sigma_mps.
  MeasurementResult updateNonHolonomic(double sigma_mps);
  /// The same with a sideways and a vertical standard deviation of their own: a roof-mounted IMU
  /// sways sideways with the body's roll in turns far more than it moves vertically, and the
  /// vertical constraint is what keeps the pitch (gravity's leak into the forward acceleration)
  /// observed in a GNSS outage.
  MeasurementResult updateNonHolonomic(double lateral_sigma_mps, double vertical_sigma_mps);

  /// Crosses a gap in the IMU stream of gap_s seconds: predicts holding `held` (steps of at most
  /// 10 ms), then adds the covariance of the motion nobody measured: an unknown constant
  /// acceleration of standard deviation accel_std (m/s^2, per axis: velocity variance
  /// (a T)^2, position (a T^2 / 2)^2, correlated) and an unknown rotation rate of rate_std
  /// (rad/s: attitude variance (w T)^2).
  Status bridgeGap(const InertialSample& held, double gap_s, double accel_std, double rate_std);
  /// The covariance part of bridgeGap alone (for a gap crossed by InsTimeline with the previous
  /// sample held).
  Status addUnmeasuredMotion(double gap_s, double accel_std, double rate_std);

  /// The error-state transition accumulated by predict() since the previous call (identity
  /// before the first), then restarts it: what an RTS smoother needs between two records. The
  /// first call switches the accumulation on (15x15 products each predict).
  Cov takeTransition();

  /// Replaces state and covariance (a fusion reset from the master: P = P_f / beta).
  Status reset(const InsState& state, const Vec3& gyro_bias, const Vec3& accel_bias, const Cov& P);

  const InsState& state() const { return s_; }
  const Vec3& gyroBias() const { return bg_; }
  const Vec3& accelBias() const { return ba_; }
  const Cov& covariance() const { return P_; }
  /// The last bias-corrected gyro sample (the antenna's lever-arm velocity needs it).
  const Vec3& lastAngularRateBody() const { return w_ib_b_; }
  const InsEkfConfig& config() const { return c_; }
  double beta() const { return c_.beta; }

 private:
  template <int M>
  MeasurementResult update(const Vec<M>& y, const Mat<M, N>& H, const Mat<M, M>& R, int kind);
  void inject(const Vec<N>& dx);
  void openUp(int kind, double innovation_norm);

  InsEkfConfig c_;
  InsState s_;
  Vec3 bg_ = Vec3::Zero(), ba_ = Vec3::Zero();
  Vec3 w_ib_b_ = Vec3::Zero();  // last bias-corrected gyro sample (lever-arm velocity)
  Cov P_ = Cov::Identity();
  Cov phi_ = Cov::Identity();
  bool track_transition_ = false;
  bool initialized_ = false;
  int rejections_[5] = {0, 0, 0, 0, 0};  // position, velocity, heading, non-holonomic, range
  bool clock_on_ = false;
  Vec<2> clk_ = Vec<2>::Zero();
  Mat<2, 2> P_cc_ = Mat<2, 2>::Zero();
  Mat<N, 2> P_xc_ = Mat<N, 2>::Zero();
  ReceiverClockNoise clock_noise_;
  double clock_sigma_[2] = {0, 0};  // initial, for the reset rule
  bool reacquiring_ = false;
  int64_t fadings_ = 0;
  double gate_[4] = {0, 0, 0, 0};  // by dof 1..3
};

/// Coarse alignment from a stationary segment: roll and pitch from the mean specific force,
/// heading given (from a magnetometer or configuration). kRankDeficient without gravity.
Status coarseAlignment(const Vec3& mean_f_b, double heading_rad, Quat* q_nb);

}  // namespace fusion::nav
