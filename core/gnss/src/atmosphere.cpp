#include "fusion/gnss/atmosphere.hpp"

#include <algorithm>
#include <cmath>

#include "fusion/gnss/ephemeris.hpp"
#include "fusion/nav/wgs84.hpp"

namespace fusion::gnss {

LookAngles lookAngles(const Eigen::Vector3d& rx, const Eigen::Vector3d& sat) {
  LookAngles la;
  if (rx.norm() < 1.0) {
    la.elevation_rad = -kGpsPi / 2;
    return la;
  }
  const auto g = nav::wgs84::ecefToGeodetic(rx);
  const Eigen::Vector3d ned =
      nav::wgs84::nedFromEcefRotation(g.lat_rad, g.lon_rad) * (sat - rx).normalized();
  la.elevation_rad = std::asin(std::clamp(-ned.z(), -1.0, 1.0));
  la.azimuth_rad = std::atan2(ned.y(), ned.x());
  if (la.azimuth_rad < 0) la.azimuth_rad += 2 * kGpsPi;
  return la;
}

double klobucharL1Delay_m(const KlobucharCoefficients& k, const GpsTime& t, double lat_rad,
                          double lon_rad, const LookAngles& look) {
  if (look.elevation_rad <= 0) return 0.0;
  // Semicircles throughout, as the ICD.
  const double E = look.elevation_rad / kGpsPi;
  const double psi = 0.0137 / (E + 0.11) - 0.022;  // Earth-centred angle
  double phi_i = lat_rad / kGpsPi + psi * std::cos(look.azimuth_rad);
  phi_i = std::clamp(phi_i, -0.416, 0.416);
  const double lambda_i =
      lon_rad / kGpsPi + psi * std::sin(look.azimuth_rad) / std::cos(phi_i * kGpsPi);
  const double phi_m = phi_i + 0.064 * std::cos((lambda_i - 1.617) * kGpsPi);
  double local = 4.32e4 * lambda_i + t.tow_s;
  local -= std::floor(local / 86400.0) * 86400.0;
  const double F = 1.0 + 16.0 * std::pow(0.53 - E, 3);
  double amp = 0, per = 0;
  for (int n = 3; n >= 0; --n) {
    amp = amp * phi_m + k.alpha[n];
    per = per * phi_m + k.beta[n];
  }
  amp = std::max(amp, 0.0);
  per = std::max(per, 72000.0);
  const double x = 2.0 * kGpsPi * (local - 50400.0) / per;
  const double delay_s =
      std::abs(x) < 1.57 ? F * (5e-9 + amp * (1.0 - x * x / 2.0 + x * x * x * x / 24.0)) : F * 5e-9;
  return kSpeedOfLight_mps * delay_s;
}

double saastamoinenDelay_m(double lat_rad, double h, double el, double humidity) {
  if (el <= 0 || h < -100.0 || h > 1e4) return 0.0;
  const double hh = std::max(h, 0.0);
  const double pressure_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * hh, 5.2568);
  const double temp_k = 15.0 - 6.5e-3 * hh + 273.16;
  const double e_hpa = 6.108 * humidity * std::exp((17.15 * temp_k - 4684.0) / (temp_k - 38.45));
  const double z = kGpsPi / 2 - el;
  const double dry = 0.0022768 * pressure_hpa /
                     (1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028 * hh / 1e3) / std::cos(z);
  const double wet = 0.002277 * (1255.0 / temp_k + 0.05) * e_hpa / std::cos(z);
  return dry + wet;
}

}  // namespace fusion::gnss
