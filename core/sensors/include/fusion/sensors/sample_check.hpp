#pragma once
// Is a sensor sample one a sensor could have produced? The one check every sample passes once,
// where it enters the estimation pipeline (the synchronizer), whoever sent it: a driver, a
// replay, or another participant on the network. A sample fails for one reason, the first found:
//
//   kNotFinite      a value or a covariance entry is NaN or infinite (a GNSS velocity or a
//                   temperature may be NaN: "not measured"; a raw satellite without pseudorange
//                   is skipped, not refused);
//   kOutOfRange     a value beyond the sensor's physical range (SampleLimits: per axis for rates,
//                   specific force and field; latitude beyond +-90 deg, longitude beyond +-180,
//                   height beyond max_altitude_m, speed beyond max_speed_mps), or more raw
//                   satellites than max_satellites;
//   kBadCovariance  a covariance that is not one: negative variance, not symmetric, not positive
//                   semi-definite, or an entry above kMaxVariance (an "I know nothing" that
//                   overflows once squared).
//
// `field` names the offending field as the wire type spells it, for the log.

#include <array>
#include <string>

namespace fusion::sensors {

struct SampleLimits {
  double max_rate_radps = 100;            // 5700 deg/s: above any MEMS full scale
  double max_specific_force_mps2 = 2000;  // 200 g
  double max_field_uT = 10000;            // 200 times the Earth's field
  double max_altitude_m = 1e5;            // |height| above the ellipsoid
  double max_speed_mps = 2000;            // GNSS velocity norm
  double max_abs_temperature_c = 200;     // a finite temperature beyond +-this
  int max_satellites = 128;               // raw GNSS: satellites in one epoch
};

/// Variances above this (m^2, (rad/s)^2 ...) are refused: their squares overflow a double.
inline constexpr double kMaxVariance = 1e100;

enum class SampleFault { kNone, kNotFinite, kOutOfRange, kBadCovariance };
/// "not_finite", "out_of_range", "bad_covariance" ("" for kNone): the counters' suffixes.
const char* toString(SampleFault f);

struct SampleVerdict {
  SampleFault fault = SampleFault::kNone;
  std::string field;
  bool ok() const { return fault == SampleFault::kNone; }
};

using Cov3 = std::array<double, 9>;  // row-major 3x3

/// A 3-vector that must be finite with every component within +-max_abs.
SampleVerdict checkVector(const char* field, double x, double y, double z, double max_abs);
/// A 3x3 covariance: finite, symmetric (to 1e-9 relative), positive semi-definite (smallest
/// eigenvalue above -1e-9 times the largest), every variance <= kMaxVariance.
SampleVerdict checkCovariance(const char* field, const Cov3& c);

SampleVerdict checkImu(const std::array<double, 3>& rate_radps,
                       const std::array<double, 3>& specific_force_mps2, const Cov3& rate_cov,
                       const Cov3& force_cov, double temperature_c, const SampleLimits& lim);
SampleVerdict checkMag(const std::array<double, 3>& field_uT, const Cov3& cov,
                       const SampleLimits& lim);
SampleVerdict checkGnssFix(double lat_deg, double lon_deg, double alt_m,
                           const std::array<double, 3>& velocity_ned_mps, const Cov3& pos_cov,
                           const Cov3& vel_cov, const SampleLimits& lim);

/// One raw GNSS satellite; the caller checks the count against max_satellites.
struct RawSatelliteValues {
  double pseudorange_m, pseudorange_variance_m2, range_rate_mps, range_rate_variance_m2ps2;
  std::array<double, 3> position_ecef_m, velocity_ecef_mps;
  double clock_bias_m;
};
SampleVerdict checkRawSatellite(const RawSatelliteValues& s);

}  // namespace fusion::sensors
