#include "fusion/gnss/spp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "fusion/estimation/consistency.hpp"
#include "fusion/nav/wgs84.hpp"

namespace fusion::gnss {

const char* satelliteUseName(SatelliteUse u) {
  switch (u) {
    case SatelliteUse::kUsed:
      return "used";
    case SatelliteUse::kNoEphemeris:
      return "no ephemeris";
    case SatelliteUse::kUnhealthy:
      return "unhealthy";
    case SatelliteUse::kNoPseudorange:
      return "no pseudorange";
    case SatelliteUse::kBelowMask:
      return "below mask";
    case SatelliteUse::kExcludedByRaim:
      return "excluded by RAIM";
  }
  return "?";
}

const char* raimResultName(RaimResult r) {
  switch (r) {
    case RaimResult::kOff:
      return "off";
    case RaimResult::kUnavailable:
      return "unavailable";
    case RaimResult::kPassed:
      return "passed";
    case RaimResult::kExcluded:
      return "excluded";
    case RaimResult::kFailed:
      return "failed";
  }
  return "?";
}

Eigen::Matrix3d SppSolution::positionCovarianceNed() const {
  const auto g = nav::wgs84::ecefToGeodetic(position_ecef_m);
  const Eigen::Matrix3d C = nav::wgs84::nedFromEcefRotation(g.lat_rad, g.lon_rad);
  return C * covariance.topLeftCorner<3, 3>() * C.transpose();
}

Eigen::Vector3d SppSolution::velocityNed() const {
  const auto g = nav::wgs84::ecefToGeodetic(position_ecef_m);
  return nav::wgs84::nedFromEcefRotation(g.lat_rad, g.lon_rad) * velocity_ecef_mps;
}

Eigen::Matrix3d SppSolution::velocityCovarianceNed() const {
  const auto g = nav::wgs84::ecefToGeodetic(position_ecef_m);
  const Eigen::Matrix3d C = nav::wgs84::nedFromEcefRotation(g.lat_rad, g.lon_rad);
  return C * velocity_covariance.topLeftCorner<3, 3>() * C.transpose();
}

namespace {

constexpr double kNearSurface_m = 6.0e6;
constexpr double kInf = std::numeric_limits<double>::infinity();  // iterate this far from the
                                                                  // centre: mask and models on
constexpr double kGamma = (kL1Hz / kL2Hz) * (kL1Hz / kL2Hz);

/// Satellite position in the ECEF frame of the reception time: the frame turned by the Earth's
/// rotation during the signal's travel.
Eigen::Vector3d rotateForTravel(const Eigen::Vector3d& rs, double travel_s) {
  const double a = kGpsEarthRate_radps * travel_s, c = std::cos(a), s = std::sin(a);
  return {c * rs.x() + s * rs.y(), -s * rs.x() + c * rs.y(), rs.z()};
}

/// Relative standard deviation of a measurement at elevation el (1 at zenith).
double elevationShape(const SppConfig& c, double el) {
  const double s = std::max(std::sin(el), 0.05);
  const double a2 = c.code_sigma_floor_m * c.code_sigma_floor_m;
  const double b2 = c.code_sigma_elevation_m * c.code_sigma_elevation_m;
  return std::sqrt((a2 + b2 / s) / (a2 + b2));
}

struct Fit {
  bool converged = false;
  std::string problem;
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();  // (H' W H)^-1
  double chi2 = 0;
  int n = 0;
  int iterations = 0;
};

class Solver {
 public:
  Solver(const ObsEpoch& epoch, const RinexNav& nav, const SppConfig& cfg, SppSolution& out)
      : epoch_(epoch), nav_(nav), cfg_(cfg), out_(out) {}

  /// Fills out_.satellites with every GPS satellite of the epoch and its state.
  void prepare() {
    for (const auto& so : epoch_.sats) {
      SppSatellite s;
      s.prn = so.prn;
      s.cn0_dbhz = so.l1().cn0_dbhz;
      const double p1 = so.l1().code_m, p2 = so.l2().code_m;
      const bool dual = cfg_.ionosphere == IonosphereModel::kDualFrequency;
      if (!std::isfinite(p1) || (dual && !std::isfinite(p2))) {
        s.use = SatelliteUse::kNoPseudorange;
        out_.satellites.push_back(s);
        continue;
      }
      s.pseudorange_m = dual ? (kGamma * p1 - p2) / (kGamma - 1.0) : p1;
      const GpsEphemeris* eph =
          selectGpsEphemeris(nav_, so.prn, epoch_.time, cfg_.max_ephemeris_age_s);
      if (!eph) {
        s.use = SatelliteUse::kNoEphemeris;
        out_.satellites.push_back(s);
        continue;
      }
      if (eph->health != 0) {
        s.use = SatelliteUse::kUnhealthy;
        out_.satellites.push_back(s);
        continue;
      }
      // Transmission time in GPST: reception (receiver clock) minus travel (from the
      // pseudorange, which holds the receiver clock too) minus the satellite clock.
      GpsTime tx = epoch_.time.plus(-p1 / kSpeedOfLight_mps);
      tx = tx.plus(-gpsSatelliteClock(*eph, tx));
      s.state = gpsSatelliteState(*eph, tx);
      s.group_delay_m = dual ? 0.0 : kSpeedOfLight_mps * eph->tgd_s;
      if (std::isfinite(so.l1().doppler_hz))
        s.range_rate_mps = -so.l1().doppler_hz * kSpeedOfLight_mps / kL1Hz;
      s.use = SatelliteUse::kUsed;
      out_.satellites.push_back(s);
    }
  }

  /// Iterated weighted least squares over the satellites marked kUsed (or kBelowMask, which is
  /// re-decided every iteration), without `skip` (an index, or -1).
  Fit fit(const Eigen::Vector4d& x0, int skip) {
    Fit f;
    f.x = x0;
    for (int it = 0; it < cfg_.max_iterations; ++it) {
      f.iterations = it + 1;
      const bool near = f.x.head<3>().norm() > kNearSurface_m;
      nav::wgs84::Geodetic g{};
      if (near) g = nav::wgs84::ecefToGeodetic(f.x.head<3>());
      std::vector<int> rows;
      std::vector<Eigen::Vector4d> H;
      std::vector<double> v, w;
      for (int k = 0; k < static_cast<int>(out_.satellites.size()); ++k) {
        SppSatellite& s = out_.satellites[static_cast<std::size_t>(k)];
        if (k == skip) continue;
        if (s.use != SatelliteUse::kUsed && s.use != SatelliteUse::kBelowMask) continue;
        const Eigen::Vector3d r = f.x.head<3>();
        double rho = (s.state.position_ecef_m - r).norm();
        const Eigen::Vector3d rs =
            rotateForTravel(s.state.position_ecef_m, rho / kSpeedOfLight_mps);
        rho = (rs - r).norm();
        const Eigen::Vector3d los = (rs - r) / rho;
        double iono = 0, tropo = 0, var_model = 0;
        double shape = 1.0;
        if (near) {
          const LookAngles la = lookAngles(r, rs);
          s.elevation_rad = la.elevation_rad;
          s.azimuth_rad = la.azimuth_rad;
          if (la.elevation_rad < cfg_.elevation_mask_rad) {
            s.use = SatelliteUse::kBelowMask;
            continue;
          }
          s.use = SatelliteUse::kUsed;
          shape = elevationShape(cfg_, la.elevation_rad);
          if (cfg_.ionosphere == IonosphereModel::kKlobuchar && nav_.klobuchar.valid) {
            iono = klobucharL1Delay_m(nav_.klobuchar, epoch_.time, g.lat_rad, g.lon_rad, la);
            var_model += std::pow(cfg_.ionosphere_model_error_fraction * iono, 2);
          }
          if (cfg_.troposphere == TroposphereModel::kSaastamoinen) {
            tropo = saastamoinenDelay_m(g.lat_rad, g.h_m, la.elevation_rad, cfg_.relative_humidity);
            var_model +=
                std::pow(cfg_.troposphere_model_sigma_m / (std::sin(la.elevation_rad) + 0.1), 2);
          }
        }
        const double code_sigma = std::sqrt(std::pow(cfg_.code_sigma_floor_m, 2) +
                                            std::pow(cfg_.code_sigma_elevation_m, 2)) *
                                  shape *
                                  (cfg_.ionosphere == IonosphereModel::kDualFrequency ? 2.98 : 1.0);
        const double var = code_sigma * code_sigma + var_model +
                           (cfg_.ura_in_weights ? s.state.position_variance_m2 : 0.0) +
                           (cfg_.ionosphere == IonosphereModel::kDualFrequency
                                ? 0.0
                                : cfg_.code_bias_sigma_m * cfg_.code_bias_sigma_m);
        const double modelled =
            rho + f.x(3) - kSpeedOfLight_mps * s.state.clock_bias_s + iono + tropo;
        s.ionosphere_m = iono;
        s.troposphere_m = tropo;
        s.sigma_m = std::sqrt(var);
        s.residual_m = (s.pseudorange_m - s.group_delay_m) - modelled;
        Eigen::Vector4d h;
        h << -los, 1.0;
        rows.push_back(k);
        H.push_back(h);
        v.push_back(s.residual_m);
        w.push_back(1.0 / var);
      }
      f.n = static_cast<int>(rows.size());
      if (f.n < 4) {
        f.problem = std::to_string(f.n) + " satellites usable, 4 needed";
        return f;
      }
      Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
      Eigen::Vector4d b = Eigen::Vector4d::Zero();
      double chi2 = 0;
      for (std::size_t j = 0; j < rows.size(); ++j) {
        N += w[j] * H[j] * H[j].transpose();
        b += w[j] * H[j] * v[j];
        chi2 += w[j] * v[j] * v[j];
      }
      Eigen::LDLT<Eigen::Matrix4d> ldlt(N);
      if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) {
        f.problem = "the satellite geometry is singular";
        return f;
      }
      const Eigen::Vector4d dx = ldlt.solve(b);
      f.x += dx;
      f.Q = ldlt.solve(Eigen::Matrix4d::Identity());
      f.chi2 = chi2;
      if (dx.norm() < 1e-4 && near) {
        // Residuals at the final point (dx was below 0.1 mm: the change is negligible).
        f.converged = true;
        return f;
      }
    }
    f.problem = "the least squares did not converge in " + std::to_string(cfg_.max_iterations) +
                " iterations";
    return f;
  }

  void velocity() {
    const Eigen::Vector3d r = out_.position_ecef_m;
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    for (int it = 0; it < 3; ++it) {
      Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
      Eigen::Vector4d b = Eigen::Vector4d::Zero();
      int n = 0;
      for (auto& s : out_.satellites) {
        s.range_rate_used = false;
        if (s.use != SatelliteUse::kUsed || !std::isfinite(s.range_rate_mps)) continue;
        const double rho0 = (s.state.position_ecef_m - r).norm();
        const double tau = rho0 / kSpeedOfLight_mps;
        const Eigen::Vector3d rs = rotateForTravel(s.state.position_ecef_m, tau);
        const Eigen::Vector3d vs = rotateForTravel(s.state.velocity_ecef_mps, tau);
        const Eigen::Vector3d los = (rs - r).normalized();
        const Eigen::Vector3d vr = x.head<3>();
        // d|rs(t - rho/c) - rr(t)|/dt: the satellite's motion seen through the light time.
        const double rate = (los.dot(vs) - los.dot(vr)) / (1.0 + los.dot(vs) / kSpeedOfLight_mps);
        const double modelled = rate + x(3) - kSpeedOfLight_mps * s.state.clock_drift_sps;
        const double sigma = cfg_.range_rate_sigma_mps * elevationShape(cfg_, s.elevation_rad);
        s.range_rate_residual_mps = s.range_rate_mps - modelled;
        s.range_rate_used = true;
        Eigen::Vector4d h;
        h << -los, 1.0;
        const double wt = 1.0 / (sigma * sigma);
        N += wt * h * h.transpose();
        b += wt * h * s.range_rate_residual_mps;
        ++n;
      }
      if (n < 4) return;
      Eigen::LDLT<Eigen::Matrix4d> ldlt(N);
      if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return;
      x += ldlt.solve(b);
      out_.velocity_covariance = ldlt.solve(Eigen::Matrix4d::Identity());
    }
    out_.velocity_valid = true;
    out_.velocity_ecef_mps = x.head<3>();
    out_.clock_drift_mps = x(3);
  }

  void detectableBiases(const Fit& f) {
    const double a = cfg_.raim_false_alarm_probability;
    const double z = std::sqrt(estimation::chiSquareQuantile(1.0 - a, 1.0)) +
                     std::sqrt(estimation::chiSquareQuantile(1.0 - 2.0 * a, 1.0));
    const Eigen::Vector3d r = f.x.head<3>();
    for (auto& s : out_.satellites) {
      if (s.use != SatelliteUse::kUsed) continue;
      const double rho = (s.state.position_ecef_m - r).norm();
      const Eigen::Vector3d rs = rotateForTravel(s.state.position_ecef_m, rho / kSpeedOfLight_mps);
      Eigen::Vector4d h;
      h << -(rs - r).normalized(), 1.0;
      const double redundancy = 1.0 - h.dot(f.Q * h) / (s.sigma_m * s.sigma_m);
      s.minimal_detectable_bias_m =
          redundancy > 1e-9 ? s.sigma_m * z / std::sqrt(redundancy) : kInf;
    }
  }

  void dops() {
    const auto g = nav::wgs84::ecefToGeodetic(out_.position_ecef_m);
    const Eigen::Matrix3d C = nav::wgs84::nedFromEcefRotation(g.lat_rad, g.lon_rad);
    Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
    for (const auto& s : out_.satellites) {
      if (s.use != SatelliteUse::kUsed) continue;
      const Eigen::Vector3d ned = C * (s.state.position_ecef_m - out_.position_ecef_m).normalized();
      Eigen::Vector4d h;
      h << -ned, 1.0;
      N += h * h.transpose();
    }
    const Eigen::Matrix4d Q = N.inverse();
    out_.dops.gdop = std::sqrt(Q.trace());
    out_.dops.pdop = std::sqrt(Q(0, 0) + Q(1, 1) + Q(2, 2));
    out_.dops.hdop = std::sqrt(Q(0, 0) + Q(1, 1));
    out_.dops.vdop = std::sqrt(Q(2, 2));
    out_.dops.tdop = std::sqrt(Q(3, 3));
  }

  void run(const Eigen::Vector3d& initial) {
    out_.time = epoch_.time;
    prepare();
    Eigen::Vector4d x0 = Eigen::Vector4d::Zero();
    x0.head<3>() = initial;
    Fit f = fit(x0, -1);
    if (!f.converged) {
      out_.problem = f.problem;
      out_.satellites_used = f.n;
      return;
    }
    const auto threshold = [&](int dof) {
      return estimation::chiSquareQuantile(1.0 - cfg_.raim_false_alarm_probability, dof);
    };
    int dof = f.n - 4;
    if (!cfg_.raim) {
      out_.raim = RaimResult::kOff;
    } else if (dof < 1) {
      out_.raim = RaimResult::kUnavailable;
    } else if (f.chi2 <= threshold(dof)) {
      out_.raim = RaimResult::kPassed;
    } else {
      out_.raim_chi_square_before = f.chi2;
      // Exclusion: the satellite whose removal leaves consistent residuals. When several removals
      // pass, the one with the smallest chi-square is taken only if it is clearly the likeliest:
      // its chi-square below the next one's by raim_identification_margin (a likelihood ratio
      // of exp(margin / 2)). Otherwise the residuals cannot tell which satellite is wrong, and
      // guessing would sometimes remove a good one and keep the fault: that is a failure.
      int best = -1, passing = 0;
      Fit best_fit;
      double second_chi2 = kInf;
      if (dof >= 2) {
        for (int k = 0; k < static_cast<int>(out_.satellites.size()); ++k) {
          if (out_.satellites[static_cast<std::size_t>(k)].use != SatelliteUse::kUsed) continue;
          std::vector<SppSatellite> saved = out_.satellites;
          Fit fk = fit(f.x, k);
          out_.satellites = saved;
          if (!fk.converged || fk.n != f.n - 1) continue;
          if (fk.chi2 <= threshold(dof - 1)) ++passing;
          if (best < 0 || fk.chi2 < best_fit.chi2) {
            if (best >= 0) second_chi2 = best_fit.chi2;
            best = k;
            best_fit = fk;
          } else {
            second_chi2 = std::min(second_chi2, fk.chi2);
          }
        }
      }
      const bool separable = second_chi2 - best_fit.chi2 >= cfg_.raim_identification_margin;
      if (best >= 0 && best_fit.chi2 <= threshold(dof - 1) && (passing == 1 || separable)) {
        out_.satellites[static_cast<std::size_t>(best)].use = SatelliteUse::kExcludedByRaim;
        out_.excluded_prn = out_.satellites[static_cast<std::size_t>(best)].prn;
        f = fit(best_fit.x, -1);  // refreshes every satellite's residual without the excluded one
        dof = f.n - 4;
        out_.raim = RaimResult::kExcluded;
      } else {
        out_.raim = RaimResult::kFailed;
        out_.raim_ambiguous = passing > 1 && best_fit.chi2 <= threshold(dof - 1);
      }
    }
    out_.position_ecef_m = f.x.head<3>();
    out_.clock_bias_m = f.x(3);
    out_.covariance = f.Q;
    out_.iterations = f.iterations;
    out_.satellites_used = f.n;
    out_.chi_square = f.chi2;
    out_.dof = dof;
    out_.chi_square_threshold = dof >= 1 ? threshold(dof) : kNaN;
    dops();
    detectableBiases(f);
    if (out_.raim == RaimResult::kFailed) {
      std::ostringstream m;
      m << "RAIM: the residuals are inconsistent with their variances (chi-square "
        << out_.raim_chi_square_before << " > " << threshold(f.n - 4) << " with " << f.n
        << " satellites) and "
        << (out_.raim_ambiguous ? "more than one single exclusion makes them consistent: the "
                                  "faulty satellite cannot be identified"
                                : "no single exclusion makes them consistent");
      out_.problem = m.str();
      return;
    }
    if (!(out_.dops.gdop <= cfg_.max_gdop)) {
      std::ostringstream m;
      m << "GDOP " << out_.dops.gdop << " is above max_gdop " << cfg_.max_gdop;
      out_.problem = m.str();
      return;
    }
    velocity();
    out_.valid = true;
  }

 private:
  const ObsEpoch& epoch_;
  const RinexNav& nav_;
  const SppConfig& cfg_;
  SppSolution& out_;
};

}  // namespace

SppSolution solveSpp(const ObsEpoch& epoch, const RinexNav& nav, const SppConfig& config,
                     const Eigen::Vector3d& initial_ecef_m) {
  SppSolution out;
  Solver(epoch, nav, config, out).run(initial_ecef_m);
  return out;
}

ObsEpoch keepHighestSatellites(const ObsEpoch& epoch, const SppSolution& sol, int count) {
  std::vector<std::pair<double, int>> used;  // (elevation, prn), NaN elevations lowest
  for (const auto& s : sol.satellites)
    if (s.use == SatelliteUse::kUsed)
      used.push_back({std::isfinite(s.elevation_rad) ? s.elevation_rad : -10.0, s.prn});
  std::sort(used.begin(), used.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  if (static_cast<int>(used.size()) > count) used.resize(static_cast<std::size_t>(count));
  ObsEpoch out = epoch;
  out.sats.clear();
  for (const auto& o : epoch.sats)
    if (std::any_of(used.begin(), used.end(), [&](const auto& u) { return u.second == o.prn; }))
      out.sats.push_back(o);
  return out;
}

}  // namespace fusion::gnss
