#include "fusion/gnss/tight_coupling.hpp"

#include <algorithm>
#include <cmath>

#include "fusion/nav/wgs84.hpp"

namespace fusion::gnss {
namespace {

Eigen::Vector3d rotateForTravel(const Eigen::Vector3d& v, double travel_s) {
  const double a = kGpsEarthRate_radps * travel_s, c = std::cos(a), s = std::sin(a);
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
}

double median(std::vector<double> v) {
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
  double med = v[m];
  if (v.size() % 2 == 0) {
    const double lower = *std::max_element(v.begin(), v.begin() + static_cast<long>(m));
    med = 0.5 * (med + lower);
  }
  return med;
}

/// The antenna's geometry against one satellite at the filter's current state.
struct Geometry {
  bool ok = false;
  double elevation_rad = 0;
  double range_m = 0, range_rate_m = 0;  // modelled, without the clock
  Eigen::Vector3d u_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever_n = Eigen::Vector3d::Zero(), lever_v_n = Eigen::Vector3d::Zero();
};

Geometry geometry(const nav::InsEkf& f, const RangeObservation& o) {
  Geometry g;
  const auto& s = f.state();
  const Eigen::Matrix3d C = s.q_nb.toRotationMatrix();
  const Eigen::Vector3d lever_b = f.config().lever_arm_b;
  g.lever_n = C * lever_b;
  g.lever_v_n = C * f.lastAngularRateBody().cross(lever_b);
  const nav::wgs84::Geodetic ant = nav::wgs84::nedToGeodetic(g.lever_n, s.pos);
  const Eigen::Vector3d r_a = nav::wgs84::geodeticToEcef(ant);
  const Eigen::Matrix3d C_ne = nav::wgs84::nedFromEcefRotation(ant.lat_rad, ant.lon_rad);
  const double tau = (o.sat_position_ecef_m - r_a).norm() / kSpeedOfLight_mps;
  const Eigen::Vector3d rs = rotateForTravel(o.sat_position_ecef_m, tau);
  const Eigen::Vector3d vs = rotateForTravel(o.sat_velocity_ecef_mps, tau);
  g.range_m = (rs - r_a).norm();
  if (!(g.range_m > 1e6)) return g;
  const Eigen::Vector3d u_e = (rs - r_a) / g.range_m;
  g.u_n = C_ne * u_e;
  g.elevation_rad = std::asin(std::clamp(-g.u_n.z(), -1.0, 1.0));
  const Eigen::Vector3d v_a_e = C_ne.transpose() * (s.v_n + g.lever_v_n);
  g.range_rate_m = (u_e.dot(vs) - u_e.dot(v_a_e)) / (1.0 + u_e.dot(vs) / kSpeedOfLight_mps);
  g.ok = true;
  return g;
}

using Vec15 = nav::Vec<nav::InsEkf::N>;

Vec15 pseudorangeRow(const Geometry& g) {
  Vec15 h = Vec15::Zero();
  h.segment<3>(0) = -g.u_n;
  h.segment<3>(6) = g.u_n.cross(g.lever_n);
  return h;
}

Vec15 rangeRateRow(const Geometry& g) {
  Vec15 h = Vec15::Zero();
  h.segment<3>(3) = -g.u_n;
  h.segment<3>(6) = g.u_n.cross(g.lever_v_n);
  return h;
}

}  // namespace

RangeObservation correctedObservation(int prn, double pr, double pr_var, double rr, double rr_var,
                                      const Eigen::Vector3d& sat_pos,
                                      const Eigen::Vector3d& sat_vel, double sat_clock_m,
                                      double sat_drift_mps, double tgd_m, double iono_m,
                                      double tropo_m) {
  RangeObservation o;
  o.prn = prn;
  o.sat_position_ecef_m = sat_pos;
  o.sat_velocity_ecef_mps = sat_vel;
  o.pseudorange_m = pr + sat_clock_m - tgd_m - iono_m - tropo_m;
  o.pseudorange_variance_m2 = pr_var;
  o.range_rate_mps = rr + sat_drift_mps;
  o.range_rate_variance_m2ps2 = rr_var;
  return o;
}

std::vector<RangeObservation> observationsFromSpp(const SppSolution& s,
                                                  double range_rate_sigma_mps) {
  std::vector<RangeObservation> out;
  for (const auto& sat : s.satellites) {
    if (sat.use == SatelliteUse::kNoEphemeris || sat.use == SatelliteUse::kUnhealthy ||
        sat.use == SatelliteUse::kNoPseudorange || !std::isfinite(sat.sigma_m))
      continue;
    out.push_back(correctedObservation(
        sat.prn, sat.pseudorange_m, sat.sigma_m * sat.sigma_m, sat.range_rate_mps,
        range_rate_sigma_mps * range_rate_sigma_mps, sat.state.position_ecef_m,
        sat.state.velocity_ecef_mps, sat.state.clock_bias_s * kSpeedOfLight_mps,
        sat.state.clock_drift_sps * kSpeedOfLight_mps, sat.group_delay_m, sat.ionosphere_m,
        sat.troposphere_m));
  }
  return out;
}

TightCouplingResult fuseRanges(nav::InsEkf& f, const std::vector<RangeObservation>& obs,
                               const TightCouplingConfig& cfg, RangeRefusals* refusals) {
  // The refusal streak of one satellite's kind of measurement: whether the next is re-acquired,
  // and its bookkeeping after the update.
  // Only while the others that fit cannot fix position and clock without it (fewer than 4): with
  // 4 or more agreeing, the refused one is the likelier outlier and stays refused.
  auto due = [&](std::map<int, int>* m, int prn, int fitting_others) {
    return m && cfg.refusals_to_reacquire > 0 && (*m)[prn] >= cfg.refusals_to_reacquire &&
           fitting_others < 4;
  };
  auto fitting = [&](std::map<int, int>* m, const std::vector<const RangeObservation*>& use,
                     int prn) {
    int n = 0;
    for (const auto* o : use)
      n += o->prn != prn && (!m || (*m)[o->prn] == 0);
    return n;
  };
  auto after = [&](std::map<int, int>* m, int prn, const nav::MeasurementResult& r,
                   TightCouplingResult& res) {
    if (!m) return;
    (*m)[prn] = r.accepted ? 0 : (*m)[prn] + 1;
    if (r.faded > 0) res.reacquired.push_back({prn, r.faded});
  };
  TightCouplingResult res;
  if (!f.initialized()) return res;
  // Satellites above the filter's mask with a usable pseudorange.
  std::vector<const RangeObservation*> use;
  for (const auto& o : obs) {
    if (!std::isfinite(o.pseudorange_m) || !(o.pseudorange_variance_m2 > 0)) continue;
    const Geometry g = geometry(f, o);
    if (!g.ok) continue;
    if (g.elevation_rad < cfg.elevation_mask_rad) {
      ++res.below_mask;
      continue;
    }
    use.push_back(&o);
  }
  // "In a row" means epoch after epoch: a satellite missing from this epoch (or its range rate)
  // starts its count again when it comes back.
  if (refusals) {
    auto prune = [&](std::map<int, int>& m, bool rate) {
      for (auto it = m.begin(); it != m.end();) {
        const bool here = std::any_of(use.begin(), use.end(), [&](const RangeObservation* o) {
          return o->prn == it->first && (!rate || std::isfinite(o->range_rate_mps));
        });
        it = here ? std::next(it) : m.erase(it);
      }
    };
    prune(refusals->pseudorange, false);
    prune(refusals->range_rate, true);
  }
  if (use.empty()) return res;
  // The clock: started from the residuals against the INS, or re-started on a common jump.
  {
    std::vector<double> y, yr, S;
    for (const auto* o : use) {
      const Geometry g = geometry(f, *o);
      y.push_back(o->pseudorange_m - g.range_m);
      const Vec15 h = pseudorangeRow(g);
      S.push_back(h.dot(f.covariance() * h) + o->pseudorange_variance_m2);
      if (std::isfinite(o->range_rate_mps)) yr.push_back(o->range_rate_mps - g.range_rate_m);
    }
    const double b = median(y);
    const double d = yr.empty() ? 0.0 : median(yr);
    double spread = 0;
    for (double v : y)
      spread = std::max(spread, std::abs(v - b));
    if (!f.receiverClockEnabled()) {
      f.setReceiverClock(b, d, std::hypot(cfg.initial_clock_bias_sigma_m, spread),
                         cfg.initial_clock_drift_sigma_mps, cfg.clock_noise);
      res.clock_started = true;
    } else if (use.size() >= 2) {
      const double offset = b - f.receiverClock()(0);
      const double sd = std::sqrt(median(S) + f.receiverClockCovariance()(0, 0));
      if (std::abs(offset) > cfg.clock_jump_sigmas * sd && spread < std::abs(offset) / 10) {
        f.setReceiverClock(b, f.receiverClock()(1),
                           std::hypot(cfg.initial_clock_bias_sigma_m, spread),
                           std::sqrt(f.receiverClockCovariance()(1, 1)), cfg.clock_noise);
        res.clock_jump = true;
      }
    }
  }
  for (const auto* o : use) {
    const Geometry g = geometry(f, *o);
    const double y = o->pseudorange_m - (g.range_m + f.receiverClock()(0));
    Eigen::Vector2d hc(1.0, 0.0);
    std::map<int, int>* streak = refusals ? &refusals->pseudorange : nullptr;
    const auto r = f.updateWithReceiverClock(y, pseudorangeRow(g), hc, o->pseudorange_variance_m2,
                                             due(streak, o->prn, fitting(streak, use, o->prn)));
    after(streak, o->prn, r, res);
    res.max_nis = std::max(res.max_nis, std::isfinite(r.nis) ? r.nis : 0.0);
    res.reset = res.reset || r.reset;
    if (r.accepted)
      ++res.pseudoranges_used;
    else
      ++res.pseudoranges_rejected;
  }
  if (cfg.use_range_rates) {
    for (const auto* o : use) {
      if (!std::isfinite(o->range_rate_mps) || !(o->range_rate_variance_m2ps2 > 0)) continue;
      const Geometry g = geometry(f, *o);
      const double y = o->range_rate_mps - (g.range_rate_m + f.receiverClock()(1));
      Eigen::Vector2d hc(0.0, 1.0);
      std::map<int, int>* streak = refusals ? &refusals->range_rate : nullptr;
      const auto r = f.updateWithReceiverClock(y, rangeRateRow(g), hc, o->range_rate_variance_m2ps2,
                                               due(streak, o->prn, fitting(streak, use, o->prn)));
      after(streak, o->prn, r, res);
      res.max_nis = std::max(res.max_nis, std::isfinite(r.nis) ? r.nis : 0.0);
      res.reset = res.reset || r.reset;
      if (r.accepted)
        ++res.range_rates_used;
      else
        ++res.range_rates_rejected;
    }
  }
  return res;
}

}  // namespace fusion::gnss
