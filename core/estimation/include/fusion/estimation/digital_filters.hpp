#pragma once
// The seed's simple digital filters. Each has a Config with units in its names, configure()
// that validates (throws ConfigError) and precomputes, and update() on the hot path.
//   moving average:   y[n] = (x[n] + ... + x[n-N+1]) / N
//   first-order low pass:  y[n] = (1 - a) y[n-1] + a x[n]
//   alpha filter:     x^_k = (1 - alpha) x-_k + alpha x~_k, x-_k from a model
//   complementary:    two sensors of one quantity, z1 with low-frequency noise, z2 with
//                     high-frequency noise: x^ = HP(z1) + LP(z2), with HP = 1 - LP
//   tilt complementary: theta_k = alpha (theta_k-1 + omega_k dt) + (1 - alpha) theta_acc,k
// Non-finite inputs are rejected (kNonFinite) and leave the filter state unchanged.

#include <cstddef>
#include <vector>

#include "fusion/estimation/status.hpp"

namespace fusion::estimation {

class MovingAverage {
 public:
  struct Config {
    std::size_t window = 3;  // samples, >= 1
  };
  MovingAverage() { configure(Config{}); }
  explicit MovingAverage(const Config& c) { configure(c); }
  void configure(const Config& c);
  /// Adds a sample; the output averages the last min(count, window) samples.
  Status update(double x);
  double value() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  std::size_t count() const { return count_; }
  void reset();

 private:
  std::vector<double> buffer_;
  std::size_t next_ = 0, count_ = 0, since_recompute_ = 0;
  double sum_ = 0;
};

class LowPassFilter {
 public:
  struct Config {
    double a = 0.2;  // smoothing factor in (0, 1]; 1 passes the input through
  };
  /// a from a cutoff frequency and sample period: a = dt / (RC + dt), RC = 1 / (2 pi f_c).
  static Config fromCutoff(double cutoff_hz, double sample_period_s);
  LowPassFilter() { configure(Config{}); }
  explicit LowPassFilter(const Config& c) { configure(c); }
  void configure(const Config& c);
  /// The first sample initializes the output (no start-up transient from zero).
  Status update(double x);
  double value() const { return y_; }
  bool initialized() const { return initialized_; }
  void reset() { initialized_ = false; }

 private:
  double a_ = 0.2, y_ = 0;
  bool initialized_ = false;
};

class AlphaFilter {
 public:
  struct Config {
    double alpha = 0.1;  // measurement weight in [0, 1]
  };
  AlphaFilter() { configure(Config{}); }
  explicit AlphaFilter(const Config& c) { configure(c); }
  void configure(const Config& c);
  void initialize(double x0) {
    x_ = x0;
    initialized_ = true;
  }
  /// Prediction from the model, x- = f(x^): the caller passes the predicted value.
  Status predict(double x_predicted);
  /// Prediction for the seed's rotation-angle example: x- = x^ + rate * dt.
  Status predictWithRate(double rate, double dt_s);
  /// Correction with a measurement: x^ = (1 - alpha) x- + alpha x~. Without a measurement, skip
  /// it (the seed's alpha = 0: prediction only).
  Status correct(double measurement);
  double value() const { return x_; }
  bool initialized() const { return initialized_; }

 private:
  double alpha_ = 0.1, x_ = 0;
  bool initialized_ = false;
};

class ComplementaryFilter {
 public:
  struct Config {
    double a = 0.02;  // low-pass factor applied to z2 (and 1 - low pass to z1), in (0, 1]
  };
  ComplementaryFilter() { configure(Config{}); }
  explicit ComplementaryFilter(const Config& c) { configure(c); }
  void configure(const Config& c);
  /// z1: sensor with low-frequency noise (kept at high frequency); z2: sensor with
  /// high-frequency noise (kept at low frequency). Implemented in the error form
  /// x^ = z1 - LP(z1 - z2), which equals HP(z1) + LP(z2) for the complementary pair.
  Status update(double z1, double z2);
  double value() const { return x_; }

 private:
  LowPassFilter difference_;
  double x_ = 0;
};

class TiltComplementaryFilter {
 public:
  struct Config {
    double alpha = 0.98;  // gyro weight in [0, 1]; time constant tau = alpha dt / (1 - alpha)
  };
  /// alpha from a time constant: alpha = tau / (tau + dt).
  static Config fromTimeConstant(double tau_s, double sample_period_s);
  TiltComplementaryFilter() { configure(Config{}); }
  explicit TiltComplementaryFilter(const Config& c) { configure(c); }
  void configure(const Config& c);
  /// theta = alpha (theta + omega dt) + (1 - alpha) theta_acc; the first call initializes from
  /// theta_acc. omega in rad/s, dt in s (>= 0), angles in rad.
  Status update(double omega_radps, double theta_acc_rad, double dt_s);
  double value() const { return theta_; }
  bool initialized() const { return initialized_; }

 private:
  double alpha_ = 0.98, theta_ = 0;
  bool initialized_ = false;
};

}  // namespace fusion::estimation
