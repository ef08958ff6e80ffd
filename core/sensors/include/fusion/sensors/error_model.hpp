#pragma once
// Sensor error models from the seed lecture and their inverse, calibration. Pure: Eigen and the
// standard library; randomness comes from a generator the caller owns.
//
// Triad (3-axis gyro, accelerometer, magnetometer), the seed's 3D gyro model:
//   calibrated  w_b = S w~ - beta                 (S: scale factor and misalignment, beta: bias)
//   error model w~  = S^-1 (w_b + beta)            (what a sensor with those errors outputs)
//   S = [[1+lx, dxy, dxz], [dyx, 1+ly, dyz], [dzx, dzy, 1+lz]]: l scale-factor errors, d small
//   misalignment angles in rad (the seed's parameter table).
// Temperature: offset O(T) = O0 + a_T (T - T_ref).
// Digital level to physical unit (ADC): x = [(DL * LSB) - O(T)] / (A * SF), LSB = V_ref / 2^n,
//   and its inverse with quantization (round to the nearest level) and saturation (clamp to the
//   converter's range, flagged).
// Noise: white noise of density N (unit/sqrt(Hz)) -> sigma = N / sqrt(dt) per sample; bias random
//   walk of density K (unit/s/sqrt(Hz)) -> increments of K sqrt(dt); bias instability as a
//   first-order Gauss-Markov process of stationary sigma and correlation time tau.

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "fusion/estimation/status.hpp"

namespace fusion::sensors {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using estimation::ConfigError;

/// The seed's calibration parameters of one triad.
struct TriadErrors {
  Vec3 scale_factor_error = Vec3::Zero();  // lambda_x, lambda_y, lambda_z (dimensionless)
  // misalignment (rad): d_xy, d_xz, d_yx, d_yz, d_zx, d_zy
  double d_xy = 0, d_xz = 0, d_yx = 0, d_yz = 0, d_zx = 0, d_zy = 0;
  Vec3 bias = Vec3::Zero();  // beta, in the calibrated unit (body frame)

  Mat3 S() const;
};

/// w_b = S w~ - beta and its inverse. Throws ConfigError when S is singular or not finite.
class TriadCalibration {
 public:
  TriadCalibration() { configure(TriadErrors{}); }
  explicit TriadCalibration(const TriadErrors& e) { configure(e); }
  void configure(const TriadErrors& e);
  /// From S and beta directly (e.g. a calibration estimated by least squares).
  void configure(const Mat3& S, const Vec3& bias);

  Vec3 calibrate(const Vec3& raw) const { return S_ * raw - bias_; }
  /// The raw output a sensor with these errors gives for the true value (the error model).
  Vec3 corrupt(const Vec3& truth) const { return S_inv_ * (truth + bias_); }
  const Mat3& S() const { return S_; }
  const Vec3& bias() const { return bias_; }

 private:
  Mat3 S_ = Mat3::Identity(), S_inv_ = Mat3::Identity();
  Vec3 bias_ = Vec3::Zero();
};

/// O(T) = O0 + a_T (T - T_ref).
struct TemperatureOffset {
  double offset0 = 0;         // O0, in the offset's unit
  double coefficient = 0;     // a_T, unit per degC
  double reference_c = 25.0;  // T_ref, degC
  double at(double temperature_c) const {
    return offset0 + coefficient * (temperature_c - reference_c);
  }
};

/// The seed's digital-level conversion of one ADC channel.
class DigitalLevelConverter {
 public:
  struct Config {
    int bits = 16;              // n, 1..32
    double v_ref = 5.0;         // V_ref, volts (> 0)
    bool bipolar = false;       // levels -2^(n-1) .. 2^(n-1)-1 instead of 0 .. 2^n - 1
    double gain = 1.0;          // A (amplifier), != 0
    double scale_factor = 1.0;  // SF, volts per physical unit, != 0
    TemperatureOffset offset;   // O(T), volts
  };
  DigitalLevelConverter() { configure(Config{}); }
  explicit DigitalLevelConverter(const Config& c) { configure(c); }
  /// Throws ConfigError naming the bad parameter.
  void configure(const Config& c);

  double lsb() const { return lsb_; }  // V_ref / 2^n
  /// x = [(DL * LSB) - O(T)] / (A * SF)
  double toPhysical(int64_t level, double temperature_c) const;
  struct Digitized {
    int64_t level = 0;
    bool saturated = false;
  };
  /// The inverse: the nearest level, clamped to the converter's range (saturated = true then).
  Digitized toLevel(double physical, double temperature_c) const;
  int64_t minLevel() const { return min_level_; }
  int64_t maxLevel() const { return max_level_; }

 private:
  Config c_;
  double lsb_ = 0;
  int64_t min_level_ = 0, max_level_ = 0;
};

/// Per-sample noise of one axis: white noise, bias random walk and bias instability.
class AxisNoise {
 public:
  struct Config {
    double white_density = 0;          // N, unit/sqrt(Hz)
    double random_walk_density = 0;    // K, unit/s/sqrt(Hz) (bias random walk)
    double instability_sigma = 0;      // stationary sigma of the Gauss-Markov bias, unit
    double instability_tau_s = 100.0;  // its correlation time, s (> 0)
  };
  AxisNoise() = default;
  explicit AxisNoise(const Config& c) { configure(c); }
  void configure(const Config& c);
  /// Advances the bias processes by dt and returns white noise + current bias for this sample.
  double sample(double dt_s, std::mt19937_64& rng);
  double bias() const { return walk_ + markov_; }

 private:
  Config c_;
  double walk_ = 0, markov_ = 0;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace fusion::sensors
