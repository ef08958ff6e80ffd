#include "fusion/sensors/sample_check.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace fusion::sensors {
namespace {

SampleVerdict fail(SampleFault f, const char* field) {
  return {f, field};
}

bool finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
bool nanOrFinite(double x) {
  return std::isnan(x) || std::isfinite(x);
}

// A raw satellite's physical bounds: pseudoranges and clock terms within 1e9 m (3 s of clock),
// orbits within 1e8 m of the Earth's centre (GEO: 4.2e7 m), velocities within 1e5 m/s.
constexpr double kMaxRange_m = 1e9, kMaxOrbit_m = 1e8, kMaxSatSpeed_mps = 1e5;

bool within3(const std::array<double, 3>& v, double max_abs) {
  return std::abs(v[0]) <= max_abs && std::abs(v[1]) <= max_abs && std::abs(v[2]) <= max_abs;
}
// NaN ("not given": the consumer skips it) or a variance in (0, kMaxVariance].
bool varianceOrNaN(double v) {
  return std::isnan(v) || (v > 0 && v <= kMaxVariance);
}

}  // namespace

const char* toString(SampleFault f) {
  switch (f) {
    case SampleFault::kNone:
      return "";
    case SampleFault::kNotFinite:
      return "not_finite";
    case SampleFault::kOutOfRange:
      return "out_of_range";
    case SampleFault::kBadCovariance:
      return "bad_covariance";
  }
  return "";
}

SampleVerdict checkVector(const char* field, double x, double y, double z, double max_abs) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
    return fail(SampleFault::kNotFinite, field);
  if (std::abs(x) > max_abs || std::abs(y) > max_abs || std::abs(z) > max_abs)
    return fail(SampleFault::kOutOfRange, field);
  return {};
}

SampleVerdict checkCovariance(const char* field, const Cov3& c) {
  for (double v : c)
    if (!std::isfinite(v)) return fail(SampleFault::kNotFinite, field);
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      m(i, j) = c[static_cast<std::size_t>(3 * i + j)];
  for (int i = 0; i < 3; ++i)
    if (!(m(i, i) >= 0) || m(i, i) > kMaxVariance) return fail(SampleFault::kBadCovariance, field);
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      const double scale = std::sqrt(m(i, i) * m(j, j));
      if (std::abs(m(i, j) - m(j, i)) > 1e-9 * scale)
        return fail(SampleFault::kBadCovariance, field);
    }
  const double largest = m.diagonal().maxCoeff();
  if (largest == 0) return {};  // all zero: "exact" (a simulated ideal sensor)
  // Scaled to the largest variance, so that a covariance of any unit is judged alike.
  const Eigen::Matrix3d s = 0.5 * (m + m.transpose()) / largest;
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(s, Eigen::EigenvaluesOnly)
                              .eigenvalues()
                              .minCoeff();
  if (!(smallest >= -1e-9)) return fail(SampleFault::kBadCovariance, field);
  return {};
}

SampleVerdict checkImu(const std::array<double, 3>& w, const std::array<double, 3>& f,
                       const Cov3& w_cov, const Cov3& f_cov, double temperature_c,
                       const SampleLimits& lim) {
  if (auto v = checkVector("angular_rate_radps", w[0], w[1], w[2], lim.max_rate_radps); !v.ok())
    return v;
  if (auto v = checkVector("specific_force_mps2", f[0], f[1], f[2], lim.max_specific_force_mps2);
      !v.ok())
    return v;
  if (auto v = checkCovariance("angular_rate_covariance", w_cov); !v.ok()) return v;
  if (auto v = checkCovariance("specific_force_covariance", f_cov); !v.ok()) return v;
  if (!nanOrFinite(temperature_c)) return fail(SampleFault::kNotFinite, "temperature_c");
  if (std::abs(temperature_c) > lim.max_abs_temperature_c)
    return fail(SampleFault::kOutOfRange, "temperature_c");
  return {};
}

SampleVerdict checkMag(const std::array<double, 3>& b, const Cov3& cov, const SampleLimits& lim) {
  if (auto v = checkVector("field_uT", b[0], b[1], b[2], lim.max_field_uT); !v.ok()) return v;
  return checkCovariance("covariance", cov);
}

SampleVerdict checkGnssFix(double lat_deg, double lon_deg, double alt_m,
                           const std::array<double, 3>& vel, const Cov3& pos_cov,
                           const Cov3& vel_cov, const SampleLimits& lim) {
  if (!std::isfinite(lat_deg)) return fail(SampleFault::kNotFinite, "lat_deg");
  if (!std::isfinite(lon_deg)) return fail(SampleFault::kNotFinite, "lon_deg");
  if (!std::isfinite(alt_m)) return fail(SampleFault::kNotFinite, "alt_m");
  if (std::abs(lat_deg) > 90) return fail(SampleFault::kOutOfRange, "lat_deg");
  if (std::abs(lon_deg) > 180) return fail(SampleFault::kOutOfRange, "lon_deg");
  if (std::abs(alt_m) > lim.max_altitude_m) return fail(SampleFault::kOutOfRange, "alt_m");
  if (auto v = checkCovariance("position_covariance_ned", pos_cov); !v.ok()) return v;
  // The velocity is optional: NaN in every component means "not measured".
  const bool no_velocity = std::isnan(vel[0]) && std::isnan(vel[1]) && std::isnan(vel[2]);
  if (!no_velocity) {
    if (!finite3(vel)) return fail(SampleFault::kNotFinite, "velocity_ned_mps");
    if (std::sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]) > lim.max_speed_mps)
      return fail(SampleFault::kOutOfRange, "velocity_ned_mps");
    bool nan_cov = true;
    for (double c : vel_cov)
      nan_cov = nan_cov && std::isnan(c);
    if (!nan_cov)
      if (auto v = checkCovariance("velocity_covariance_ned", vel_cov); !v.ok()) return v;
  }
  return {};
}

SampleVerdict checkRawSatellite(const RawSatelliteValues& s) {
  if (std::isnan(s.pseudorange_m)) return {};  // no pseudorange: nothing to fuse
  if (!std::isfinite(s.pseudorange_m)) return fail(SampleFault::kNotFinite, "pseudorange_m");
  if (!finite3(s.position_ecef_m)) return fail(SampleFault::kNotFinite, "sat_position_ecef_m");
  if (!finite3(s.velocity_ecef_mps)) return fail(SampleFault::kNotFinite, "sat_velocity_ecef_mps");
  if (!std::isfinite(s.clock_bias_m)) return fail(SampleFault::kNotFinite, "sat_clock_bias_m");
  if (!nanOrFinite(s.range_rate_mps)) return fail(SampleFault::kNotFinite, "range_rate_mps");
  if (std::abs(s.pseudorange_m) > kMaxRange_m)
    return fail(SampleFault::kOutOfRange, "pseudorange_m");
  if (!within3(s.position_ecef_m, kMaxOrbit_m))
    return fail(SampleFault::kOutOfRange, "sat_position_ecef_m");
  if (!within3(s.velocity_ecef_mps, kMaxSatSpeed_mps))
    return fail(SampleFault::kOutOfRange, "sat_velocity_ecef_mps");
  if (std::abs(s.clock_bias_m) > kMaxRange_m)
    return fail(SampleFault::kOutOfRange, "sat_clock_bias_m");
  if (std::abs(s.range_rate_mps) > kMaxSatSpeed_mps)
    return fail(SampleFault::kOutOfRange, "range_rate_mps");
  if (!varianceOrNaN(s.pseudorange_variance_m2))
    return fail(SampleFault::kBadCovariance, "pseudorange_variance_m2");
  if (!varianceOrNaN(s.range_rate_variance_m2ps2))
    return fail(SampleFault::kBadCovariance, "range_rate_variance_m2ps2");
  return {};
}

}  // namespace fusion::sensors
