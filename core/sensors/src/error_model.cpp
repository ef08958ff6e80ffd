#include "fusion/sensors/error_model.hpp"

#include <Eigen/LU>
#include <cmath>
#include <string>

namespace fusion::sensors {

Mat3 TriadErrors::S() const {
  Mat3 s;
  s << 1 + scale_factor_error.x(), d_xy, d_xz,  //
      d_yx, 1 + scale_factor_error.y(), d_yz,   //
      d_zx, d_zy, 1 + scale_factor_error.z();
  return s;
}

void TriadCalibration::configure(const TriadErrors& e) {
  configure(e.S(), e.bias);
}

void TriadCalibration::configure(const Mat3& S, const Vec3& bias) {
  if (!S.allFinite() || !bias.allFinite())
    throw ConfigError("calibration", "S and bias must be finite", "NaN or inf");
  Eigen::FullPivLU<Mat3> lu(S);
  if (!lu.isInvertible() || std::abs(S.determinant()) < 1e-6)
    throw ConfigError("calibration.S", "must be invertible (det >= 1e-6)",
                      std::to_string(S.determinant()));
  S_ = S;
  S_inv_ = lu.inverse();  // 3x3, once at configuration: applied to every simulated sample
  bias_ = bias;
}

void DigitalLevelConverter::configure(const Config& c) {
  if (c.bits < 1 || c.bits > 32)
    throw ConfigError("adc.bits", "must be in 1..32", std::to_string(c.bits));
  if (!(c.v_ref > 0) || !std::isfinite(c.v_ref))
    throw ConfigError("adc.v_ref", "must be a positive voltage", std::to_string(c.v_ref));
  if (c.gain == 0 || !std::isfinite(c.gain))
    throw ConfigError("adc.gain", "must be finite and non-zero", std::to_string(c.gain));
  if (c.scale_factor == 0 || !std::isfinite(c.scale_factor))
    throw ConfigError("adc.scale_factor", "must be finite and non-zero",
                      std::to_string(c.scale_factor));
  c_ = c;
  const double levels = std::ldexp(1.0, c.bits);
  lsb_ = c.v_ref / levels;
  const int64_t n = int64_t{1} << c.bits;
  min_level_ = c.bipolar ? -(n / 2) : 0;
  max_level_ = c.bipolar ? n / 2 - 1 : n - 1;
}

double DigitalLevelConverter::toPhysical(int64_t level, double temperature_c) const {
  return (static_cast<double>(level) * lsb_ - c_.offset.at(temperature_c)) /
         (c_.gain * c_.scale_factor);
}

DigitalLevelConverter::Digitized DigitalLevelConverter::toLevel(double physical,
                                                                double temperature_c) const {
  Digitized d;
  const double volts = physical * c_.gain * c_.scale_factor + c_.offset.at(temperature_c);
  const double level = std::nearbyint(volts / lsb_);
  if (!(level >= static_cast<double>(min_level_))) {  // also NaN
    d.level = min_level_;
    d.saturated = true;
  } else if (level > static_cast<double>(max_level_)) {
    d.level = max_level_;
    d.saturated = true;
  } else {
    d.level = static_cast<int64_t>(level);
  }
  return d;
}

void AxisNoise::configure(const Config& c) {
  if (c.white_density < 0 || c.random_walk_density < 0 || c.instability_sigma < 0)
    throw ConfigError("noise", "densities and sigmas must be >= 0", "negative");
  if (!(c.instability_tau_s > 0))
    throw ConfigError("noise.instability_tau_s", "must be > 0",
                      std::to_string(c.instability_tau_s));
  c_ = c;
  walk_ = markov_ = 0;
}

double AxisNoise::sample(double dt_s, std::mt19937_64& rng) {
  if (!(dt_s > 0)) return bias();
  walk_ += c_.random_walk_density * std::sqrt(dt_s) * normal_(rng);
  const double phi = std::exp(-dt_s / c_.instability_tau_s);
  markov_ = phi * markov_ + c_.instability_sigma * std::sqrt(1.0 - phi * phi) * normal_(rng);
  return c_.white_density / std::sqrt(dt_s) * normal_(rng) + bias();
}

}  // namespace fusion::sensors
