#pragma once
// GPS broadcast ephemeris to satellite position, velocity and clock (IS-GPS-200, 20.3.3.4.3 and
// 20.3.3.3.3), with the ICD's constants (they differ from WGS-84's GM in the 7th digit).

#include <Eigen/Core>

#include "fusion/gnss/rinex.hpp"

namespace fusion::gnss {

inline constexpr double kGpsGM_m3ps2 = 3.986005e14;  // IS-GPS-200 value of GM
inline constexpr double kGpsEarthRate_radps = 7.2921151467e-5;
inline constexpr double kGpsPi = 3.1415926535898;  // IS-GPS-200 value of pi

struct SatelliteState {
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();  // in ECEF at the time asked for
  Eigen::Vector3d velocity_ecef_mps = Eigen::Vector3d::Zero();
  double clock_bias_s = 0;  // satellite clock offset incl. the relativistic term, not TGD
  double clock_drift_sps = 0;
  double position_variance_m2 = 0;  // URA^2 of the ephemeris (signal-in-space range error)
};

/// Satellite state at GPS time `t` (transmission time) from one broadcast ephemeris.
SatelliteState gpsSatelliteState(const GpsEphemeris& eph, const GpsTime& t);

/// The URA (m) the broadcast accuracy stands for: the nominal value of the smallest URA index that
/// covers it (2.4 m at best); 6144 m when it is unknown or worse.
double userRangeAccuracy_m(double sv_accuracy_m);

/// Satellite clock offset at `t` (polynomial plus relativistic term), seconds.
double gpsSatelliteClock(const GpsEphemeris& eph, const GpsTime& t);

/// The ephemeris of `prn` whose toe is nearest to `t` within `max_age_s` (IS-GPS-200's fit
/// interval is 4 h: 2 h either side), or nullptr. Unhealthy ephemerides are returned too: the
/// caller decides (and reports) what to do with them.
const GpsEphemeris* selectGpsEphemeris(const RinexNav& nav, int prn, const GpsTime& t,
                                       double max_age_s = 7200.0);

}  // namespace fusion::gnss
