#include "fusion/gnss/ephemeris.hpp"

#include <cmath>

namespace fusion::gnss {
namespace {

struct Kepler {
  double E;   // eccentric anomaly
  double dt;  // t - toe
};

Kepler solveKepler(const GpsEphemeris& eph, const GpsTime& t) {
  const double a = eph.sqrt_a_sqrtm * eph.sqrt_a_sqrtm;
  const double n = std::sqrt(kGpsGM_m3ps2 / (a * a * a)) + eph.delta_n_radps;
  const double dt = t.minus(eph.toe);
  const double M = eph.m0_rad + n * dt;
  double E = M;
  for (int k = 0; k < 30; ++k) {  // Newton: converges in 3-4 steps for e < 0.1
    const double dE = (E - eph.e * std::sin(E) - M) / (1.0 - eph.e * std::cos(E));
    E -= dE;
    if (std::abs(dE) < 1e-14) break;
  }
  return {E, dt};
}

Eigen::Vector3d position(const GpsEphemeris& eph, const GpsTime& t) {
  const Kepler k = solveKepler(eph, t);
  const double a = eph.sqrt_a_sqrtm * eph.sqrt_a_sqrtm;
  const double sE = std::sin(k.E), cE = std::cos(k.E);
  const double nu = std::atan2(std::sqrt(1.0 - eph.e * eph.e) * sE, cE - eph.e);
  const double phi = nu + eph.omega_rad;
  const double s2 = std::sin(2 * phi), c2 = std::cos(2 * phi);
  const double u = phi + eph.cus_rad * s2 + eph.cuc_rad * c2;
  const double r = a * (1.0 - eph.e * cE) + eph.crs_m * s2 + eph.crc_m * c2;
  const double i = eph.i0_rad + eph.idot_radps * k.dt + eph.cis_rad * s2 + eph.cic_rad * c2;
  const double x = r * std::cos(u), y = r * std::sin(u);
  const double Omega = eph.omega0_rad + (eph.omega_dot_radps - kGpsEarthRate_radps) * k.dt -
                       kGpsEarthRate_radps * eph.toe.tow_s;
  const double cO = std::cos(Omega), sO = std::sin(Omega), ci = std::cos(i), si = std::sin(i);
  return {x * cO - y * ci * sO, x * sO + y * ci * cO, y * si};
}

}  // namespace

double userRangeAccuracy_m(double sv_accuracy_m) {
  // IS-GPS-200 20.3.3.3.1.3: URA index N stands for "at most" these values; RINEX writes metres
  // (some writers write the index's nominal value, some 0 for index 0).
  static const double table[] = {2.4,  3.4,   4.85,  6.85,  9.65,   13.65,  24.0,  48.0,
                                 96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
  if (!(sv_accuracy_m >= 0)) return 6144.0;
  for (double v : table)
    if (sv_accuracy_m <= v) return v;
  return 6144.0;
}

double gpsSatelliteClock(const GpsEphemeris& eph, const GpsTime& t) {
  const double dt = t.minus(eph.toc);
  const Kepler k = solveKepler(eph, t);
  // Relativistic term F e sqrt(A) sin E, F = -2 sqrt(GM) / c^2.
  const double F = -2.0 * std::sqrt(kGpsGM_m3ps2) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
  return eph.af0_s + eph.af1_sps * dt + eph.af2_sps2 * dt * dt +
         F * eph.e * eph.sqrt_a_sqrtm * std::sin(k.E);
}

SatelliteState gpsSatelliteState(const GpsEphemeris& eph, const GpsTime& t) {
  SatelliteState s;
  s.position_ecef_m = position(eph, t);
  // Velocity by a central difference over +-1 ms: the truncation error (jerk * h^2 / 6) is
  // below 1e-9 m/s, the rounding error about 2e-6 m/s.
  constexpr double h = 1e-3;
  s.velocity_ecef_mps = (position(eph, t.plus(h)) - position(eph, t.plus(-h))) / (2 * h);
  s.clock_bias_s = gpsSatelliteClock(eph, t);
  const double dtc = t.minus(eph.toc);
  // Polynomial rate plus the rate of the relativistic term: F e sqrt(A) cos E dE/dt,
  // dE/dt = n / (1 - e cos E) (a few 1e-12 s/s: millimetres per second).
  const Kepler k = solveKepler(eph, t);
  const double a = eph.sqrt_a_sqrtm * eph.sqrt_a_sqrtm;
  const double n = std::sqrt(kGpsGM_m3ps2 / (a * a * a)) + eph.delta_n_radps;
  const double F = -2.0 * std::sqrt(kGpsGM_m3ps2) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
  s.clock_drift_sps =
      eph.af1_sps + 2.0 * eph.af2_sps2 * dtc +
      F * eph.e * eph.sqrt_a_sqrtm * std::cos(k.E) * n / (1.0 - eph.e * std::cos(k.E));
  const double ura = userRangeAccuracy_m(eph.sv_accuracy_m);
  s.position_variance_m2 = ura * ura;
  return s;
}

const GpsEphemeris* selectGpsEphemeris(const RinexNav& nav, int prn, const GpsTime& t,
                                       double max_age_s) {
  const GpsEphemeris* best = nullptr;
  double best_age = max_age_s;
  for (const auto& e : nav.gps) {
    if (e.prn != prn) continue;
    const double age = std::abs(t.minus(e.toe));
    if (age <= best_age) {
      // On a tie, the later upload (the newer data set) wins.
      if (best && age == best_age && e.transmission_tow_s < best->transmission_tow_s) continue;
      best = &e;
      best_age = age;
    }
  }
  return best;
}

}  // namespace fusion::gnss
