#include "fusion/nav/wgs84.hpp"

#include <cmath>

namespace fusion::nav::wgs84 {

double transverseRadius(double lat) {
  const double s = std::sin(lat);
  return kSemiMajorAxis_m / std::sqrt(1.0 - kEccentricitySquared * s * s);
}

double meridianRadius(double lat) {
  const double s = std::sin(lat);
  const double d = 1.0 - kEccentricitySquared * s * s;
  return kSemiMajorAxis_m * (1.0 - kEccentricitySquared) / (d * std::sqrt(d));
}

Vec3 geodeticToEcef(const Geodetic& g) {
  const double N = transverseRadius(g.lat_rad);
  const double cl = std::cos(g.lat_rad), sl = std::sin(g.lat_rad);
  return {(N + g.h_m) * cl * std::cos(g.lon_rad), (N + g.h_m) * cl * std::sin(g.lon_rad),
          (N * (1.0 - kEccentricitySquared) + g.h_m) * sl};
}

Geodetic ecefToGeodetic(const Vec3& r) {
  Geodetic g;
  const double p = std::hypot(r.x(), r.y());
  g.lon_rad = std::atan2(r.y(), r.x());
  // Fixed-point iteration lat = atan2(z + e^2 N sin lat, p), well defined at the poles.
  double lat = std::atan2(r.z(), p * (1.0 - kEccentricitySquared));
  for (int i = 0; i < 20; ++i) {
    const double N = transverseRadius(lat);
    const double next = std::atan2(r.z() + kEccentricitySquared * N * std::sin(lat), p);
    const bool done = std::abs(next - lat) < 1e-14;
    lat = next;
    if (done) break;
  }
  g.lat_rad = lat;
  const double N = transverseRadius(lat);
  const double cl = std::cos(lat), sl = std::sin(lat);
  // h along the normal, valid for every latitude.
  g.h_m = p * cl + r.z() * sl - N * (1.0 - kEccentricitySquared * sl * sl);
  return g;
}

Mat3 nedFromEcefRotation(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Mat3 C;
  C << -sl * co, -sl * so, cl,  //
      -so, co, 0,               //
      -cl * co, -cl * so, -sl;
  return C;
}

Vec3 ecefToNed(const Vec3& r_e, const Geodetic& ref) {
  return nedFromEcefRotation(ref.lat_rad, ref.lon_rad) * (r_e - geodeticToEcef(ref));
}

Vec3 nedToEcef(const Vec3& r_n, const Geodetic& ref) {
  return geodeticToEcef(ref) + nedFromEcefRotation(ref.lat_rad, ref.lon_rad).transpose() * r_n;
}

double normalGravity(double lat, double h) {
  const double s2 = std::sin(lat) * std::sin(lat);
  // Somigliana: gamma = (a gamma_e cos^2 + b gamma_p sin^2) / sqrt(a^2 cos^2 + b^2 sin^2)
  const double k =
      (kSemiMinorAxis_m * kGravityPole_mps2) / (kSemiMajorAxis_m * kGravityEquator_mps2) - 1.0;
  const double g0 =
      kGravityEquator_mps2 * (1.0 + k * s2) / std::sqrt(1.0 - kEccentricitySquared * s2);
  const double a = kSemiMajorAxis_m;
  const double m = kEarthRate_radps * kEarthRate_radps * a * a * kSemiMinorAxis_m / kGM_m3ps2;
  return g0 * (1.0 - 2.0 / a * (1.0 + kFlattening + m - 2.0 * kFlattening * s2) * h +
               3.0 * h * h / (a * a));
}

}  // namespace fusion::nav::wgs84
