#pragma once
// Simulated sensors on a scenario trajectory. Each sensor owns its own copy of the trajectory and
// its own random generator (seeded from the scenario seed and the sensor kind), so the IMU,
// magnetometer and GNSS of one scenario can be simulated in different processes and still give
// exactly the same samples as in one.
//
// Triad error model (the seed's, sensors/error_model.hpp), in the sensor frame:
//   raw = S^-1 (truth + beta + O(T) + noise), then saturation to +-range and quantization to
//   `resolution`; noise = white (density N) + bias random walk + Gauss-Markov bias instability;
//   O(T) = a_T (T - T_ref) per axis, T(t) = T0 + rate * t.
// Mounting: R_bs = dcmFromEuler(mounting) rotates sensor vectors into the body frame; a sensor
// measures R_bs' times the body quantity. Drivers undo it with the same angles.

#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fusion/sensors/error_model.hpp"
#include "fusion/sim/trajectory.hpp"

namespace fusion::sim {

struct TriadModel {
  sensors::TriadErrors errors;                  // S (scale factor, misalignment) and beta
  sensors::AxisNoise::Config noise;             // the same for each axis
  Vec3 temperature_coefficient = Vec3::Zero();  // a_T per axis, unit per degC
  double reference_temperature_c = 25.0;
  double range = std::numeric_limits<double>::infinity();  // saturation, +-range
  double resolution = 0;                                   // quantization step, 0: none
};

/// An injected fault or outage: [start_s, start_s + duration_s) of scenario time, with an
/// offset where the fault has one (a GNSS jump in NED metres, a magnetometer step in sensor-frame
/// microtesla).
struct FaultWindow {
  double start_s = 0, duration_s = 0;
  Vec3 offset = Vec3::Zero();
  bool contains(double t_s) const { return t_s >= start_s && t_s < start_s + duration_s; }
};

/// A sensor's own sample clock on the vehicle's time base: sample k is taken at
///   t_k = k T + offset_s + u_k jitter_s,   u_k uniform in [-1, 1] (its own random stream),
/// and stamped with t_k: the stamp is the true sample instant, off any common grid, as a real
/// sensor's is. |offset_s| < T and jitter_s < T / 2 keep the samples in order and one per period.
struct SampleClock {
  double offset_s = 0, jitter_s = 0;
};

/// The sample times of one stream: the k-th sample's time of a SampleClock.
class SampleTimes {
 public:
  SampleTimes() = default;
  /// Throws ConfigError (naming `what`) when the clock breaks the rule above.
  SampleTimes(int64_t period_ns, const SampleClock& clock, uint64_t seed, const std::string& what);
  /// The time of the next sample (k = 0, 1, ...).
  int64_t next();
  int64_t periodNs() const { return period_ns_; }

 private:
  int64_t period_ns_ = 1, offset_ns_ = 0, k_ = 0;
  double jitter_ns_ = 0;
  std::mt19937_64 rng_;
};

/// One injected fault or outage, as written to the run's faults.csv.
struct FaultEvent {
  int64_t start_ns = 0, end_ns = 0;
  std::string sensor, kind, detail;
};

struct ImuSimConfig {
  SampleClock clock;  // sample times (default: exactly k / rate_hz)
  double rate_hz = 100;
  std::vector<FaultWindow> outages;  // no samples (the IMU goes silent)
  TriadModel gyro, accel;            // rad/s, m/s^2
  double temperature_c = 25.0, temperature_rate_cps = 0.0;
  nav::EulerZYX mounting;  // sensor with respect to body
  uint64_t seed = 1;
};

struct ImuSample {
  int64_t t_ns = 0;
  Vec3 gyro_radps = Vec3::Zero(), accel_mps2 = Vec3::Zero();  // sensor frame, with errors
  double temperature_c = 25.0;
  bool saturated = false;
};

/// Integer sample period of a rate; throws ConfigError for a rate <= 0 or above 1 MHz.
int64_t periodNs(double rate_hz, const std::string& what);

/// Applies a triad model to one sample (noise processes advance by dt_s).
class TriadSimulator {
 public:
  TriadSimulator() = default;
  explicit TriadSimulator(const TriadModel& m);
  Vec3 apply(const Vec3& truth, double temperature_c, double dt_s, std::mt19937_64& rng,
             bool* saturated);
  Vec3 bias() const;  // the current total bias (beta + bias processes), before S^-1
  /// bias() plus the temperature offset at temperature_c.
  Vec3 bias(double temperature_c) const;

 private:
  TriadModel m_;
  sensors::TriadCalibration cal_;
  sensors::AxisNoise noise_[3];
};

class ImuSim {
 public:
  ImuSim(const TrajectoryConfig& trajectory, const ImuSimConfig& config);
  /// The next sample (t = 0, period, 2 period ...); false after the scenario's end.
  bool next(ImuSample& out, TruthState* truth = nullptr);
  int64_t periodNs() const { return times_.periodNs(); }
  /// The errors in the last sample, body frame, as an additive bias on the calibrated output:
  /// beta + bias processes + a_T (T - T_ref) (white noise excluded). What a filter's bias states
  /// should converge to when the driver applies no calibration.
  Vec3 gyroBiasBody() const { return R_sb_.transpose() * gyro_bias_; }
  std::vector<FaultEvent> faults() const;
  Vec3 accelBiasBody() const { return R_sb_.transpose() * accel_bias_; }

 private:
  Trajectory traj_;
  ImuSimConfig c_;
  SampleTimes times_;
  nav::Mat3 R_sb_;
  std::mt19937_64 rng_;
  TriadSimulator gyro_, accel_;
  Vec3 gyro_bias_ = Vec3::Zero(), accel_bias_ = Vec3::Zero();
};

struct MagSimConfig {
  SampleClock clock;  // sample times (default: exactly k / rate_hz)
  double rate_hz = 50;
  std::vector<FaultWindow> outages;  // no samples
  std::vector<FaultWindow> steps;    // offset (sensor frame, uT) added: a new hard iron
  double intensity_uT = 50.0, inclination_rad = 1.0, declination_rad = 0.0;
  TriadModel triad;  // bias = hard iron (uT), S = soft iron
  nav::EulerZYX mounting;
  uint64_t seed = 1;
};

struct MagSample {
  int64_t t_ns = 0;
  Vec3 field_uT = Vec3::Zero();  // sensor frame
};

/// Earth field in NED from intensity, inclination (down positive) and declination (east of
/// north positive): B [cos I cos D, cos I sin D, sin I].
Vec3 magneticFieldNed(double intensity, double inclination_rad, double declination_rad);

class MagSim {
 public:
  MagSim(const TrajectoryConfig& trajectory, const MagSimConfig& config);
  bool next(MagSample& out, TruthState* truth = nullptr);
  std::vector<FaultEvent> faults() const;

 private:
  Trajectory traj_;
  MagSimConfig c_;
  SampleTimes times_;
  nav::Mat3 R_sb_;
  Vec3 field_n_;
  std::mt19937_64 rng_;
  TriadSimulator triad_;
};

/// A simulated satellite constellation for the gnss driver (scenario `gnss.constellation`): the
/// driver then publishes raw measurements at the receiver's epochs and fixes solved from them
/// (core/gnss ConstellationSim and single-point positioning) instead of this file's fix model.
struct ConstellationScenario {
  bool enabled = false;
  int gps_week = 2300;  // GPS time of the scenario start
  double gps_tow_s = 0;
  double phase_rad = 0;  // rotates the constellation (another sky)
  double elevation_mask_rad = 10.0 * nav::kDegToRad;
  double code_sigma_m = 1.0, range_rate_sigma_mps = 0.05;
  double clock_bias_m = 3.0e4, clock_drift_mps = 1.5;
  double clock_phase_psd_m2ps = 0.01, clock_frequency_psd_m2ps3 = 0.04;
  struct Limit {  // at most `count` satellites (the highest) in [start_s, start_s + duration_s)
    double start_s = 0, duration_s = 0;
    int count = 0;
  };
  std::vector<Limit> few_satellites;
  /// The satellite limit at t_s, or -1 (all in view).
  int limitAt(double t_s) const {
    for (const auto& l : few_satellites)
      if (t_s >= l.start_s && t_s < l.start_s + l.duration_s) return l.count;
    return -1;
  }
};

struct GnssSimConfig {
  SampleClock clock;  // sample times (default: exactly k / rate_hz)
  double rate_hz = 10;
  double latency_s = 0;           // delivered this long after the measurement time
  Vec3 pos_std_m{1.0, 1.0, 2.0};  // N, E, D white noise
  Vec3 vel_std_mps{0.05, 0.05, 0.1};
  Vec3 lever_arm_b_m = Vec3::Zero();  // antenna in body FRD
  std::vector<FaultWindow> outages;
  std::vector<FaultWindow> jumps;  // offset: NED metres
  std::vector<FaultWindow> freezes;
  ConstellationScenario constellation;
  uint64_t seed = 1;
};

struct GnssSample {
  int64_t t_ns = 0;          // measurement time
  int64_t available_ns = 0;  // when the receiver delivers it (t + latency)
  nav::wgs84::Geodetic pos;  // antenna, with errors
  Vec3 v_n = Vec3::Zero();
  Vec3 pos_std_m = Vec3::Zero(), vel_std_mps = Vec3::Zero();  // what the receiver reports
  std::string fault;                                          // "" | "jump" | "frozen"
};

class GnssSim {
 public:
  GnssSim(const TrajectoryConfig& trajectory, const GnssSimConfig& config);
  bool next(GnssSample& out, TruthState* truth = nullptr);
  std::vector<FaultEvent> faults() const;

 private:
  Trajectory traj_;
  GnssSimConfig c_;
  SampleTimes times_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool have_last_ = false;
  GnssSample last_;
};

}  // namespace fusion::sim
