#pragma once
// Two descriptions of one IMU must agree: the noise densities a filter assumes, and the
// covariance the IMU's samples carry (its driver's density squared times its nominal rate).
// After `samples` samples the check measures the rate from their stamps, turns each published
// variance into the density it implies (sqrt(var / rate)) and compares: more than max_ratio apart
// either way is a mismatch (the multicopter ran overconfident with default densities half its
// IMU's real noise). Once per run; a variance that is not positive and finite is not compared.
#include <cmath>
#include <cstdint>
#include <optional>

namespace fusion::nav {

struct ImuNoiseVerdict {
  double rate_hz = 0;                  // measured from the stamps
  double implied_density[2] = {0, 0};  // gyro (rad/s/sqrt(Hz)), accelerometer (m/s^2/sqrt(Hz))
  double ratio[2] = {0, 0};            // the filter's density over the implied one
  bool compared[2] = {false, false};   // a usable variance and rate
  bool mismatch[2] = {false, false};   // compared, and ratio outside [1/max_ratio, max_ratio]
};

class ImuNoiseCheck {
 public:
  ImuNoiseCheck(double gyro_density, double accel_density, int samples = 200,
                double max_ratio = 2.0)
      : own_{gyro_density, accel_density}, samples_(samples), max_ratio_(max_ratio) {}

  /// One IMU sample: its stamp and the published variance of one gyro and one accelerometer
  /// axis (the first sample's are compared). The verdict once, at the samples-th sample.
  std::optional<ImuNoiseVerdict> add(int64_t t_ns, double gyro_var, double accel_var) {
    if (done_) return std::nullopt;
    if (n_++ == 0) {
      t0_ = t_ns;
      var_[0] = gyro_var;
      var_[1] = accel_var;
      return std::nullopt;
    }
    if (n_ < samples_) return std::nullopt;
    done_ = true;
    ImuNoiseVerdict v;
    v.rate_hz = static_cast<double>(n_ - 1) / (static_cast<double>(t_ns - t0_) * 1e-9);
    for (int i = 0; i < 2; ++i) {
      if (!(var_[i] > 0) || !std::isfinite(var_[i]) || !(v.rate_hz > 0)) continue;
      v.compared[i] = true;
      v.implied_density[i] = std::sqrt(var_[i] / v.rate_hz);
      v.ratio[i] = own_[i] / v.implied_density[i];
      v.mismatch[i] = !(v.ratio[i] >= 1.0 / max_ratio_ && v.ratio[i] <= max_ratio_);
    }
    return v;
  }
  bool done() const { return done_; }

 private:
  double own_[2];
  int samples_;
  double max_ratio_;
  int64_t n_ = 0, t0_ = 0;
  double var_[2] = {0, 0};
  bool done_ = false;
};

}  // namespace fusion::nav
