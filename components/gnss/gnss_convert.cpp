// The gnss driver's conversions (gnss_driver.hpp): parameters into the solver's settings, replay
// rows and receiver solutions into fixes, solutions into raw records, fixes into GnssFix.
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "fusion/estimation/status.hpp"
#include "fusion/nav/wgs84.hpp"
#include "gnss_driver.hpp"

namespace fusion::components::gnss_driver {

void fillFix(msg::GnssFix& m, const Fix& f) {
  m.header().stamp_ns(f.t_ns);
  m.header().frame_id("antenna");
  m.lat_deg(f.lat_deg);
  m.lon_deg(f.lon_deg);
  m.alt_m(f.alt_m);
  m.velocity_ned_mps().x(f.vel_ned_mps.x());
  m.velocity_ned_mps().y(f.vel_ned_mps.y());
  m.velocity_ned_mps().z(f.vel_ned_mps.z());
  std::array<double, 9> cp{}, cv{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      cp[static_cast<std::size_t>(3 * r + c)] = f.pos_cov(r, c);
      cv[static_cast<std::size_t>(3 * r + c)] = f.vel_cov(r, c);
    }
  m.position_covariance_ned(cp);
  m.velocity_covariance_ned(cv);
  m.fix_type(static_cast<uint8_t>(f.fix_type));
  m.num_sats(static_cast<uint8_t>(f.num_sats));
}

RowOptions rowOptions(const runtime::Params& p) {
  RowOptions o;
  const auto& ps = p.getDoubleList("pos_std_m");
  const auto& vs = p.getDoubleList("vel_std_mps");
  o.pos_std_m = Eigen::Vector3d(ps[0], ps[1], ps[2]);
  o.vel_std_mps = Eigen::Vector3d(vs[0], vs[1], vs[2]);
  o.velocity_up = p.getString("vertical_velocity") == "up";
  o.alt_offset_m = p.getString("altitude") == "msl" ? p.getDouble("geoid_height_m") : 0.0;
  o.rtklib_quality = p.getBool("rtklib_quality");
  o.max_altitude_m = p.getDouble("max_altitude_m");
  o.max_speed_mps = p.getDouble("max_speed_mps");
  return o;
}

std::map<std::string, std::string> nativeColumns() {
  return {{"lat", "lat_deg"},       {"lon", "lon_deg"},       {"alt", "alt_m"},
          {"vel_n", "vel_n_mps"},   {"vel_e", "vel_e_mps"},   {"vel_d", "vel_d_mps"},
          {"std_n", "std_n_m"},     {"std_e", "std_e_m"},     {"std_d", "std_d_m"},
          {"std_vn", "std_vn_mps"}, {"std_ve", "std_ve_mps"}, {"std_vd", "std_vd_mps"},
          {"fix_type", "fix_type"}, {"num_sats", "num_sats"}};
}

std::map<std::string, double> siFactors(double fa, double fl, double fv) {
  return {{"lat", fa},    {"lon", fa},    {"alt", fl},     {"vel_n", fv},  {"vel_e", fv},
          {"vel_d", fv},  {"std_n", fl},  {"std_e", fl},   {"std_d", fl},  {"std_vn", fv},
          {"std_ve", fv}, {"std_vd", fv}, {"fix_type", 1}, {"num_sats", 1}};
}

std::string fixFromRow(const std::vector<double>& row, int64_t t_ns, const RowOptions& o,
                       const std::string& where, Fix* fix, std::string* why) {
  Fix& f = *fix;
  f.t_ns = t_ns;
  f.lat_deg = row[0];
  f.lon_deg = row[1];
  f.alt_m = row[2] + o.alt_offset_m;
  if (!std::isfinite(f.lat_deg) || !std::isfinite(f.lon_deg) || !std::isfinite(f.alt_m) ||
      std::abs(f.lat_deg) > 90 || std::abs(f.lon_deg) > 360) {
    *why = where + ": position not finite or out of range";
    return "bad_position";
  }
  f.vel_ned_mps = Eigen::Vector3d(row[3], row[4], o.velocity_up ? -row[5] : row[5]);
  if (!f.vel_ned_mps.allFinite()) f.vel_ned_mps.setConstant(NAN);  // no velocity in this fix
  const bool has_v = f.vel_ned_mps.allFinite();
  if (std::abs(f.alt_m) > o.max_altitude_m || (has_v && f.vel_ned_mps.norm() > o.max_speed_mps)) {
    *why = where + ": height " + std::to_string(f.alt_m) + " m or speed " +
           std::to_string(has_v ? f.vel_ned_mps.norm() : 0.0) +
           " m/s beyond max_altitude_m / max_speed_mps";
    return "implausible";
  }
  bool bad_std = false;
  f.pos_cov.setZero();
  f.vel_cov.setZero();
  for (int i = 0; i < 3; ++i) {
    const double sp = row[static_cast<std::size_t>(6 + i)];
    const double sv = row[static_cast<std::size_t>(9 + i)];
    if ((std::isfinite(sp) && sp < 0) || (std::isfinite(sv) && sv < 0) || std::isinf(sp) ||
        std::isinf(sv))
      bad_std = true;
    const double ps = std::isfinite(sp) && sp > 0 ? sp : o.pos_std_m[i];
    const double vs = std::isfinite(sv) && sv > 0 ? sv : o.vel_std_mps[i];
    f.pos_cov(i, i) = ps * ps;
    f.vel_cov(i, i) = vs * vs;
  }
  if (bad_std) {
    *why = where + ": negative or infinite standard deviation";
    return "bad_variance";
  }
  const double q = row[12];
  f.fix_type = !std::isfinite(q)  ? 1
               : o.rtklib_quality ? (q == 1   ? 3
                                     : q == 2 ? 2
                                              : 1)
                                  : static_cast<int>(q);
  f.num_sats = std::isfinite(row[13]) ? static_cast<int>(row[13]) : 0;
  return "";
}

Fix fixFromSim(const sim::GnssSample& s) {
  return Fix{s.t_ns,
             s.pos.lat_rad * 180 / M_PI,
             s.pos.lon_rad * 180 / M_PI,
             s.pos.h_m,
             s.v_n,
             s.pos_std_m.cwiseAbs2().asDiagonal(),
             s.vel_std_mps.cwiseAbs2().asDiagonal(),
             1,
             12};
}

Fix fixFromSolution(const gnss::SppSolution& sol, int64_t rx_ns) {
  Fix f;
  f.t_ns = rx_ns - std::llround(sol.clock_bias_m / gnss::kSpeedOfLight_mps * 1e9);
  const auto g = nav::wgs84::ecefToGeodetic(sol.position_ecef_m);
  f.lat_deg = g.lat_rad * 180 / M_PI;
  f.lon_deg = g.lon_rad * 180 / M_PI;
  f.alt_m = g.h_m;
  f.pos_cov = sol.positionCovarianceNed();
  if (sol.velocity_valid) {
    f.vel_ned_mps = sol.velocityNed();
    f.vel_cov = sol.velocityCovarianceNed();
  } else {
    f.vel_ned_mps.setConstant(NAN);
    f.vel_cov.setZero();
  }
  f.fix_type = 1;
  f.num_sats = sol.satellites_used;
  return f;
}

void fillRaw(msg::GnssRaw& m, const gnss::SppSolution& sol, int week, double tow_s,
             int64_t stamp_ns, double range_rate_sigma_mps) {
  m.header().stamp_ns(stamp_ns);
  m.header().frame_id("antenna");
  m.gps_week(static_cast<uint32_t>(week));
  m.gps_tow_s(tow_s);
  auto& sats = m.satellites();
  sats.clear();
  for (const auto& s : sol.satellites) {
    if (s.use == gnss::SatelliteUse::kNoEphemeris || s.use == gnss::SatelliteUse::kUnhealthy ||
        s.use == gnss::SatelliteUse::kNoPseudorange)
      continue;
    msg::GnssSatellite g;
    g.system('G');
    g.prn(static_cast<uint8_t>(s.prn));
    g.pseudorange_m(s.pseudorange_m);
    g.pseudorange_variance_m2(s.sigma_m * s.sigma_m);
    g.range_rate_mps(s.range_rate_mps);
    g.range_rate_variance_m2ps2(range_rate_sigma_mps * range_rate_sigma_mps);
    g.cn0_dbhz(s.cn0_dbhz);
    g.sat_range_variance_m2(s.state.position_variance_m2);
    g.sat_position_ecef_m().x(s.state.position_ecef_m.x());
    g.sat_position_ecef_m().y(s.state.position_ecef_m.y());
    g.sat_position_ecef_m().z(s.state.position_ecef_m.z());
    g.sat_velocity_ecef_mps().x(s.state.velocity_ecef_mps.x());
    g.sat_velocity_ecef_mps().y(s.state.velocity_ecef_mps.y());
    g.sat_velocity_ecef_mps().z(s.state.velocity_ecef_mps.z());
    g.sat_clock_bias_m(s.state.clock_bias_s * gnss::kSpeedOfLight_mps);
    g.sat_clock_drift_mps(s.state.clock_drift_sps * gnss::kSpeedOfLight_mps);
    g.group_delay_m(s.group_delay_m);
    g.ionosphere_m(s.ionosphere_m);
    g.troposphere_m(s.troposphere_m);
    g.elevation_deg(s.elevation_rad * 180 / M_PI);
    g.azimuth_deg(s.azimuth_rad * 180 / M_PI);
    g.used_in_fix(sol.valid && s.use == gnss::SatelliteUse::kUsed);
    sats.push_back(g);
  }
}

RinexSettings rinexSettings(const runtime::Params& p, const gnss::RinexNav& nav,
                            const std::string& name) {
  RinexSettings r;
  const std::string nav_path = p.getString("navigation_file");
  const auto leap = p.getInt("leap_seconds");
  if (p.getString("time_base") == "gpst") {
    r.leap_seconds = 0;
  } else if (leap >= 0) {
    r.leap_seconds = static_cast<int>(leap);
  } else if (nav.leap_seconds) {
    r.leap_seconds = *nav.leap_seconds;
  } else {
    throw estimation::ConfigError(name + ".parameters.leap_seconds",
                                  "the navigation file has no LEAP SECONDS line: set "
                                  "leap_seconds (GPST - UTC, 18 since 2017) or time_base gpst",
                                  nav_path);
  }
  r.time_offset_ns = std::llround(p.getDouble("time_offset_s") * 1e9);
  gnss::SppConfig& spp = r.spp;
  const std::string iono = p.getString("ionosphere");
  spp.ionosphere = iono == "klobuchar"        ? gnss::IonosphereModel::kKlobuchar
                   : iono == "dual_frequency" ? gnss::IonosphereModel::kDualFrequency
                                              : gnss::IonosphereModel::kNone;
  if (spp.ionosphere == gnss::IonosphereModel::kKlobuchar && !nav.klobuchar.valid)
    throw estimation::ConfigError(name + ".parameters.ionosphere",
                                  "klobuchar needs the navigation file's ION ALPHA/BETA (or "
                                  "GPSA/GPSB) lines, which it has not: use dual_frequency or "
                                  "none",
                                  nav_path);
  spp.troposphere = p.getString("troposphere") == "saastamoinen"
                        ? gnss::TroposphereModel::kSaastamoinen
                        : gnss::TroposphereModel::kNone;
  spp.elevation_mask_rad = p.getDouble("elevation_mask_deg") * M_PI / 180.0;
  spp.code_sigma_floor_m = p.getDouble("code_sigma_floor_m");
  spp.code_sigma_elevation_m = p.getDouble("code_sigma_elevation_m");
  spp.range_rate_sigma_mps = p.getDouble("range_rate_sigma_mps");
  spp.raim = p.getBool("raim");
  spp.raim_false_alarm_probability = p.getDouble("raim_false_alarm_probability");
  spp.max_gdop = p.getDouble("max_gdop");
  return r;
}

gnss::ConstellationConfig constellationConfig(const sim::GnssSimConfig& g) {
  const auto& k = g.constellation;
  gnss::ConstellationConfig cc;
  cc.reference = gnss::GpsTime{k.gps_week, k.gps_tow_s};
  cc.phase_rad = k.phase_rad;
  cc.elevation_mask_rad = k.elevation_mask_rad;
  cc.code_sigma_m = k.code_sigma_m;
  cc.range_rate_sigma_mps = k.range_rate_sigma_mps;
  cc.clock_bias_m = k.clock_bias_m;
  cc.clock_drift_mps = k.clock_drift_mps;
  cc.clock_noise.phase_psd_m2ps = k.clock_phase_psd_m2ps;
  cc.clock_noise.frequency_psd_m2ps3 = k.clock_frequency_psd_m2ps3;
  cc.seed = g.seed;
  return cc;
}

gnss::SppConfig constellationSpp(const sim::GnssSimConfig& g) {
  const auto& k = g.constellation;
  gnss::SppConfig spp;
  spp.ionosphere = gnss::IonosphereModel::kNone;
  spp.troposphere = gnss::TroposphereModel::kNone;
  spp.ura_in_weights = false;
  spp.code_sigma_floor_m = k.code_sigma_m;
  spp.code_sigma_elevation_m = 0.0;
  spp.code_bias_sigma_m = 0.0;
  spp.range_rate_sigma_mps = k.range_rate_sigma_mps;
  spp.elevation_mask_rad = k.elevation_mask_rad;
  return spp;
}

Fix fixFromReceiver(const gnss::ReceiverFix& r, int64_t t_ns, const RowOptions& o) {
  Fix f;
  f.t_ns = t_ns;
  f.lat_deg = r.lat_deg;
  f.lon_deg = r.lon_deg;
  f.alt_m = r.height_m;
  const bool gst =
      std::isfinite(r.sigma_lat_m) && std::isfinite(r.sigma_lon_m) && std::isfinite(r.sigma_alt_m);
  const Eigen::Vector3d sd =
      gst ? Eigen::Vector3d(r.sigma_lat_m, r.sigma_lon_m, r.sigma_alt_m) : o.pos_std_m;
  f.pos_cov = sd.cwiseAbs2().asDiagonal();
  if (std::isfinite(r.vel_n_mps) && std::isfinite(r.vel_e_mps)) {
    f.vel_ned_mps = Eigen::Vector3d(r.vel_n_mps, r.vel_e_mps, 0.0);
    f.vel_cov = Eigen::Vector3d(o.vel_std_mps[0] * o.vel_std_mps[0],
                                o.vel_std_mps[1] * o.vel_std_mps[1], 100.0 * 100.0)
                    .asDiagonal();
  } else {
    f.vel_ned_mps = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  f.fix_type = r.quality == 4 ? 3 : r.quality == 5 ? 2 : r.quality == 6 ? 4 : 1;
  f.num_sats = r.num_sats;
  return f;
}

void SppReceiver::configure(gnss::RinexNav nav, const gnss::SppConfig& spp,
                            const Eigen::Vector3d& seed) {
  nav_ = std::move(nav);
  spp_ = spp;
  seed_ = seed;
}

EpochTexts SppReceiver::solve(const gnss::ObsEpoch& e, int64_t rx_ns, const std::string& where,
                              int keep) {
  EpochTexts texts;
  sol_ = gnss::solveSpp(e, nav_, spp_, seed_);
  if (keep >= 0)
    sol_ = gnss::solveSpp(gnss::keepHighestSatellites(e, sol_, keep), nav_, spp_, seed_);
  fillRaw(raw_, sol_, e.time.week, e.time.tow_s, rx_ns, spp_.range_rate_sigma_mps);
  if (sol_.raim == gnss::RaimResult::kExcluded) {
    ++raim_excluded_;
    std::ostringstream os;
    os << "RAIM excluded G" << sol_.excluded_prn << " at GPST " << e.time.tow_s << " s (chi-square "
       << sol_.raim_chi_square_before << " over " << sol_.chi_square_threshold << ")";
    texts.info = os.str();
  }
  if (sol_.raim == gnss::RaimResult::kFailed) ++raim_failed_;
  if (sol_.raim == gnss::RaimResult::kUnavailable) ++raim_unavailable_;
  if (sol_.valid) {
    seed_ = sol_.position_ecef_m;
    ++fixes_;
    return texts;
  }
  const auto n = ++no_fix_;
  if (n <= 20 || n % 100 == 0) {
    std::ostringstream os;
    os << "no fix at GPST week " << e.time.week << " " << e.time.tow_s << " s (" << where
       << "): " << sol_.problem
       << (n == 20 ? " (further epochs without a fix are counted in epochs_without_fix, every "
                     "100th logged)"
                   : "");
    texts.warn = os.str();
  }
  return texts;
}

EpochWindows::EpochWindows(const std::vector<double>& v, int group, const std::string& key) {
  if (v.size() % static_cast<std::size_t>(group))
    throw estimation::ConfigError(
        key, group == 2 ? "needs start, duration pairs" : "needs start, duration, count triples",
        std::to_string(v.size()) + " values");
  for (std::size_t i = 0; i + static_cast<std::size_t>(group) - 1 < v.size();
       i += static_cast<std::size_t>(group)) {
    const double value = group == 3 ? v[i + 2] : 0.0;
    if (value != std::floor(value) || value < 0 || value > 64)
      throw estimation::ConfigError(key, "a count is a whole number of satellites (0 .. 64)",
                                    std::to_string(value));
    windows_.push_back(
        {std::llround(v[i] * 1e9), std::llround((v[i] + v[i + 1]) * 1e9), static_cast<int>(value)});
  }
}

int EpochWindows::at(int64_t t_ns, bool* changed) {
  if (first_ns_ < 0) first_ns_ = t_ns;
  int n = -1;
  for (const auto& w : windows_)
    if (t_ns - first_ns_ >= w.start_ns && t_ns - first_ns_ < w.end_ns) n = w.value;
  *changed = n != last_;
  last_ = n;
  return n;
}

void antennaEcef(const sim::TruthState& truth, const Eigen::Vector3d& lever, Eigen::Vector3d* r_e,
                 Eigen::Vector3d* v_e) {
  const Eigen::Matrix3d C = truth.q_nb.toRotationMatrix();
  const auto ant = nav::wgs84::nedToGeodetic(C * lever, truth.pos);
  *r_e = nav::wgs84::geodeticToEcef(ant);
  const Eigen::Matrix3d C_en =
      nav::wgs84::nedFromEcefRotation(ant.lat_rad, ant.lon_rad).transpose();
  *v_e = C_en * (truth.v_n + C * truth.w_nb_b.cross(lever));
}

std::string rinexSummary(const gnss::RinexObs& obs, const gnss::RinexNav& nav) {
  std::string skipped;
  for (const auto& [code, n] : obs.skipped.observables)
    skipped += " " + code + " (" + std::to_string(n) + ")";
  std::ostringstream os;
  os << "rinex: " << obs.epochs.size() << " epochs of " << obs.header.marker_name << " (RINEX "
     << obs.header.version << "), " << nav.gps.size()
     << " GPS ephemerides; skipped: " << obs.skipped.other_system_satellites
     << " satellite records of other systems, " << obs.skipped.event_records << " event records, "
     << nav.other_system_records << " navigation records of other systems, observables not used:"
     << (skipped.empty() ? std::string(" none") : skipped);
  return os.str();
}

}  // namespace fusion::components::gnss_driver
