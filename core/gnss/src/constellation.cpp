#include "fusion/gnss/constellation.hpp"

#include <algorithm>
#include <cmath>

#include "fusion/gnss/atmosphere.hpp"

namespace fusion::gnss {
namespace {

// Light-time solution: the range from the satellite's position at transmission, in the ECEF
// frame of reception, to the receiver at reception time t; sets the satellite clock too.
double lightTimeRange(const GpsEphemeris& eph, const Eigen::Vector3d& r, const GpsTime& t,
                      double* sat_clock_s, Eigen::Vector3d* sat_pos) {
  double tau = 0.07;
  Eigen::Vector3d rr;
  for (int it = 0; it < 10; ++it) {
    const Eigen::Vector3d rs = gpsSatelliteState(eph, t.plus(-tau)).position_ecef_m;
    const double a = kGpsEarthRate_radps * tau;
    rr = Eigen::Vector3d(std::cos(a) * rs.x() + std::sin(a) * rs.y(),
                         -std::sin(a) * rs.x() + std::cos(a) * rs.y(), rs.z());
    tau = (rr - r).norm() / kSpeedOfLight_mps;
  }
  *sat_clock_s = gpsSatelliteClock(eph, t.plus(-tau));
  if (sat_pos) *sat_pos = rr;
  return tau * kSpeedOfLight_mps;
}

}  // namespace

ConstellationSim::ConstellationSim(const ConstellationConfig& c) : c_(c), rng_(c.seed) {
  nav_.version = 3.03;
  nav_.leap_seconds = 18;
  const double sqrt_a = std::sqrt(26559.7e3);
  int prn = 1;
  for (int p = 0; p < c_.planes; ++p) {
    for (int k = 0; k < c_.satellites_per_plane; ++k, ++prn) {
      GpsEphemeris e;
      e.prn = prn;
      e.toc = c_.reference;
      e.toe = c_.reference;
      e.sqrt_a_sqrtm = sqrt_a;
      e.i0_rad = c_.inclination_rad;
      e.omega0_rad = c_.phase_rad + 2.0 * kGpsPi * p / c_.planes;
      // Walker phasing 24/6/1: plane p's satellites shifted by p * 360 / 24 deg.
      e.m0_rad = c_.phase_rad + 2.0 * kGpsPi * k / c_.satellites_per_plane +
                 2.0 * kGpsPi * p / (c_.planes * c_.satellites_per_plane);
      e.omega_dot_radps = -8.0e-9;
      e.sv_accuracy_m = 0.0;
      e.af0_s = 1e-5 * (prn % 7 - 3);  // satellite clocks of tens of microseconds
      e.af1_sps = 1e-12 * (prn % 5 - 2);
      e.iode = e.iodc = 1;
      e.fit_interval_h = 4;
      nav_.gps.push_back(e);
    }
  }
  clock_ << c_.clock_bias_m, c_.clock_drift_mps;
}

ObsEpoch ConstellationSim::measure(double t_s, const Eigen::Vector3d& r, const Eigen::Vector3d& v,
                                   int max_satellites) {
  // Receiver clock random process over the step (exact discretisation of the two-state model).
  const double dt = std::max(0.0, t_s - last_t_s_);
  last_t_s_ = t_s;
  if (dt > 0) {
    const double sp = c_.clock_noise.phase_psd_m2ps, sf = c_.clock_noise.frequency_psd_m2ps3;
    Eigen::Matrix2d Q;
    Q << sp * dt + sf * dt * dt * dt / 3, sf * dt * dt / 2, sf * dt * dt / 2, sf * dt;
    const Eigen::Matrix2d L = Q.llt().matrixL();
    std::normal_distribution<double> n;
    clock_ = Eigen::Vector2d(clock_(0) + dt * clock_(1), clock_(1)) +
             L * Eigen::Vector2d(n(rng_), n(rng_));
  }
  const GpsTime t = c_.reference.plus(t_s);
  struct Seen {
    double elevation;
    SatObservation obs;
  };
  std::vector<Seen> seen;
  std::normal_distribution<double> n;
  for (const auto& eph : nav_.gps) {
    double dts = 0;
    Eigen::Vector3d rs;
    const double rho = lightTimeRange(eph, r, t, &dts, &rs);
    const LookAngles la = lookAngles(r, rs);
    if (la.elevation_rad < c_.elevation_mask_rad) continue;
    // Range rate by differentiating the light-time range along the receiver's motion.
    constexpr double h = 0.01;
    double d1 = 0, d0 = 0;
    const double rho1 = lightTimeRange(eph, r + v * h, t.plus(h), &d1, nullptr);
    const double rho0 = lightTimeRange(eph, r - v * h, t.plus(-h), &d0, nullptr);
    const double rate = (rho1 - rho0) / (2 * h) - kSpeedOfLight_mps * (d1 - d0) / (2 * h);
    SatObservation o;
    o.prn = eph.prn;
    o.band[0].code_m = rho + clock_(0) - kSpeedOfLight_mps * dts + eph.tgd_s * kSpeedOfLight_mps +
                       c_.code_sigma_m * n(rng_);
    o.band[0].code_type = "C1C";
    const double measured_rate = rate + clock_(1) + c_.range_rate_sigma_mps * n(rng_);
    o.band[0].doppler_hz = -measured_rate * kL1Hz / kSpeedOfLight_mps;
    seen.push_back({la.elevation_rad, o});
  }
  std::sort(seen.begin(), seen.end(),
            [](const Seen& a, const Seen& b) { return a.elevation > b.elevation; });
  if (max_satellites >= 0 && static_cast<int>(seen.size()) > max_satellites)
    seen.resize(static_cast<std::size_t>(max_satellites));
  std::sort(seen.begin(), seen.end(),
            [](const Seen& a, const Seen& b) { return a.obs.prn < b.obs.prn; });
  ObsEpoch e;
  e.time = t.plus(clock_(0) / kSpeedOfLight_mps);  // the receiver's own stamp
  for (auto& s : seen)
    e.sats.push_back(s.obs);
  return e;
}

}  // namespace fusion::gnss
