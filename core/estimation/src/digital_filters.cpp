#include "fusion/estimation/digital_filters.hpp"

#include <cmath>
#include <numeric>
#include <string>

namespace fusion::estimation {
namespace {

void requireInRange(const char* name, double v, double lo, double hi, bool lo_open) {
  const bool ok_lo = lo_open ? v > lo : v >= lo;
  if (!(ok_lo && v <= hi))
    throw ConfigError(name,
                      std::string("must be in ") + (lo_open ? "(" : "[") + std::to_string(lo) +
                          ", " + std::to_string(hi) + "]",
                      std::to_string(v));
}

constexpr double kPi = 3.14159265358979323846;

}  // namespace

void MovingAverage::configure(const Config& c) {
  if (c.window < 1) throw ConfigError("moving_average.window", "must be >= 1", "0");
  buffer_.assign(c.window, 0.0);
  reset();
}

void MovingAverage::reset() {
  std::fill(buffer_.begin(), buffer_.end(), 0.0);
  next_ = count_ = since_recompute_ = 0;
  sum_ = 0;
}

Status MovingAverage::update(double x) {
  if (!std::isfinite(x)) return Status::kNonFinite;
  sum_ += x - buffer_[next_];
  buffer_[next_] = x;
  next_ = (next_ + 1) % buffer_.size();
  if (count_ < buffer_.size()) ++count_;
  // The running sum drifts by rounding; recompute it once per window.
  if (++since_recompute_ >= buffer_.size()) {
    sum_ = std::accumulate(buffer_.begin(), buffer_.end(), 0.0);
    since_recompute_ = 0;
  }
  return Status::kOk;
}

LowPassFilter::Config LowPassFilter::fromCutoff(double cutoff_hz, double sample_period_s) {
  requireInRange("low_pass.cutoff_hz", cutoff_hz, 0.0, INFINITY, true);
  requireInRange("low_pass.sample_period_s", sample_period_s, 0.0, INFINITY, true);
  const double rc = 1.0 / (2.0 * kPi * cutoff_hz);
  return Config{sample_period_s / (rc + sample_period_s)};
}

void LowPassFilter::configure(const Config& c) {
  requireInRange("low_pass.a", c.a, 0.0, 1.0, true);
  a_ = c.a;
  initialized_ = false;
}

Status LowPassFilter::update(double x) {
  if (!std::isfinite(x)) return Status::kNonFinite;
  y_ = initialized_ ? (1.0 - a_) * y_ + a_ * x : x;
  initialized_ = true;
  return Status::kOk;
}

void AlphaFilter::configure(const Config& c) {
  requireInRange("alpha_filter.alpha", c.alpha, 0.0, 1.0, false);
  alpha_ = c.alpha;
}

Status AlphaFilter::predict(double x_predicted) {
  if (!initialized_) return Status::kNotInitialized;
  if (!std::isfinite(x_predicted)) return Status::kNonFinite;
  x_ = x_predicted;
  return Status::kOk;
}

Status AlphaFilter::predictWithRate(double rate, double dt_s) {
  if (!std::isfinite(rate) || !std::isfinite(dt_s)) return Status::kNonFinite;
  if (dt_s < 0) return Status::kOutOfOrder;
  return predict(x_ + rate * dt_s);
}

Status AlphaFilter::correct(double measurement) {
  if (!std::isfinite(measurement)) return Status::kNonFinite;
  if (!initialized_) {
    initialize(measurement);
    return Status::kOk;
  }
  x_ = (1.0 - alpha_) * x_ + alpha_ * measurement;
  return Status::kOk;
}

void ComplementaryFilter::configure(const Config& c) {
  difference_.configure(LowPassFilter::Config{c.a});
}

Status ComplementaryFilter::update(double z1, double z2) {
  if (!std::isfinite(z1) || !std::isfinite(z2)) return Status::kNonFinite;
  difference_.update(z1 - z2);
  x_ = z1 - difference_.value();
  return Status::kOk;
}

TiltComplementaryFilter::Config TiltComplementaryFilter::fromTimeConstant(double tau_s,
                                                                          double sample_period_s) {
  requireInRange("tilt_filter.time_constant_s", tau_s, 0.0, INFINITY, false);
  requireInRange("tilt_filter.sample_period_s", sample_period_s, 0.0, INFINITY, true);
  return Config{tau_s / (tau_s + sample_period_s)};
}

void TiltComplementaryFilter::configure(const Config& c) {
  requireInRange("tilt_filter.alpha", c.alpha, 0.0, 1.0, false);
  alpha_ = c.alpha;
  initialized_ = false;
}

Status TiltComplementaryFilter::update(double omega_radps, double theta_acc_rad, double dt_s) {
  if (!std::isfinite(omega_radps) || !std::isfinite(theta_acc_rad) || !std::isfinite(dt_s))
    return Status::kNonFinite;
  if (dt_s < 0) return Status::kOutOfOrder;
  if (!initialized_) {
    theta_ = theta_acc_rad;
    initialized_ = true;
    return Status::kOk;
  }
  theta_ = alpha_ * (theta_ + omega_radps * dt_s) + (1.0 - alpha_) * theta_acc_rad;
  return Status::kOk;
}

}  // namespace fusion::estimation
