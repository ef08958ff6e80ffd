#pragma once
// WGS-84 ellipsoid, geodetic <-> ECEF <-> local NED, and normal gravity.
// Angles in radians inside (degrees only at the edges, in names that say so); heights are
// ellipsoidal, in metres.

#include "fusion/nav/rotation.hpp"

namespace fusion::nav::wgs84 {

inline constexpr double kSemiMajorAxis_m = 6378137.0;
inline constexpr double kFlattening = 1.0 / 298.257223563;
inline constexpr double kSemiMinorAxis_m = kSemiMajorAxis_m * (1.0 - kFlattening);
inline constexpr double kEccentricitySquared = kFlattening * (2.0 - kFlattening);
inline constexpr double kEarthRate_radps = 7.292115e-5;
inline constexpr double kGM_m3ps2 = 3.986004418e14;
inline constexpr double kGravityEquator_mps2 = 9.7803253359;  // normal gravity at the equator
inline constexpr double kGravityPole_mps2 = 9.8321849378;     // normal gravity at the poles

struct Geodetic {
  double lat_rad = 0, lon_rad = 0, h_m = 0;
};

/// Geodetic from degrees (lat, lon) and metres.
inline Geodetic fromDegrees(double lat_deg, double lon_deg, double h_m) {
  return {lat_deg * kDegToRad, lon_deg * kDegToRad, h_m};
}

/// Prime-vertical (transverse) radius of curvature N(lat).
double transverseRadius(double lat_rad);
/// Meridian radius of curvature M(lat).
double meridianRadius(double lat_rad);

Vec3 geodeticToEcef(const Geodetic& g);
/// Iterative inverse (converges to < 1e-12 rad and < 1e-6 m everywhere, the poles included).
Geodetic ecefToGeodetic(const Vec3& r_e);

/// C_ne: rotates ECEF vectors into the NED frame at (lat, lon): v_n = C_ne v_e.
Mat3 nedFromEcefRotation(double lat_rad, double lon_rad);

/// NED coordinates of an ECEF point relative to a reference point.
Vec3 ecefToNed(const Vec3& r_e, const Geodetic& ref);
Vec3 nedToEcef(const Vec3& r_n, const Geodetic& ref);
inline Vec3 geodeticToNed(const Geodetic& g, const Geodetic& ref) {
  return ecefToNed(geodeticToEcef(g), ref);
}
inline Geodetic nedToGeodetic(const Vec3& r_n, const Geodetic& ref) {
  return ecefToGeodetic(nedToEcef(r_n, ref));
}

/// Magnitude of WGS-84 normal gravity (Somigliana's formula) at latitude and ellipsoidal height,
/// with the second-order free-air height correction; valid for |h| up to about 20 km.
double normalGravity(double lat_rad, double h_m);
/// Normal gravity vector in NED (down component only, to the accuracy of this model).
inline Vec3 gravityNed(double lat_rad, double h_m) {
  return {0, 0, normalGravity(lat_rad, h_m)};
}

}  // namespace fusion::nav::wgs84
