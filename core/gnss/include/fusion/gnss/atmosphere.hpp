#pragma once
// Signal delays of the atmosphere: the broadcast Klobuchar ionosphere model (IS-GPS-200
// 20.3.3.5.2.5) and the Saastamoinen troposphere model with a standard atmosphere.

#include <Eigen/Core>

#include "fusion/gnss/rinex.hpp"

namespace fusion::gnss {

/// Elevation and azimuth (radians; azimuth from north, clockwise) of a satellite seen from a
/// receiver, both in ECEF. Elevation is -pi/2 when the receiver position is not set (zero).
struct LookAngles {
  double elevation_rad = 0;
  double azimuth_rad = 0;
};
LookAngles lookAngles(const Eigen::Vector3d& receiver_ecef_m, const Eigen::Vector3d& sat_ecef_m);

/// L1 ionospheric group delay (m) of the Klobuchar model at GPS time t, for a receiver at
/// geodetic (lat, lon) seeing a satellite at the given look angles. Scale by (f1/f)^2 for other
/// frequencies.
double klobucharL1Delay_m(const KlobucharCoefficients& k, const GpsTime& t, double lat_rad,
                          double lon_rad, const LookAngles& look);

/// Tropospheric delay (m) of the Saastamoinen model at ellipsoidal height h (standard
/// atmosphere: 1013.25 hPa, 15 C at sea level, the given relative humidity). 0 below the horizon
/// or outside -100 m .. 10 km (where the standard atmosphere does not hold).
double saastamoinenDelay_m(double lat_rad, double height_m, double elevation_rad,
                           double relative_humidity = 0.7);

}  // namespace fusion::gnss
