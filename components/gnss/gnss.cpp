// gnss: the GNSS receiver driver. Sources: sim (a scenario's receiver, with latency, outages and
// injected faults, each logged when it starts), replay (a sensor-log folder's gnss.csv, or any
// table such as RTKLIB's .pos through a column mapping) or rinex (a RINEX observation file and a
// GPS navigation file: its own single-point solution, core/gnss). Publishes GnssFix with
// covariance; with rinex also GnssRaw, the raw measurements per satellite.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "../common/driver.hpp"
#include "fusion/gnss/constellation.hpp"
#include "fusion/gnss/spp.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/scenario/scenario.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::QosRole;

const std::vector<std::string> kFields = {"lat",    "lon",    "alt",      "vel_n",   "vel_e",
                                          "vel_d",  "std_n",  "std_e",    "std_d",   "std_vn",
                                          "std_ve", "std_vd", "fix_type", "num_sats"};

class GnssDriver : public PublishingDriver<msg::GnssFix> {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "GNSS driver: simulated or replayed fixes -> GnssFix with covariance";
    s.params = commonParams("gnss", {"sim", "replay", "rinex"}, kFields);
    s.subscribes_by_name = vehicleTimeTopics;
    s.check = [](const runtime::LaunchConfig& cfg, const std::string& instance) {
      auto problems = checkSource(cfg, instance);
      const auto& p = cfg.components.at(instance).params;
      if (p.getString("source") == "rinex" && p.getString("navigation_file").empty())
        problems.push_back({"parameters.navigation_file", "required with source rinex"});
      // The observation file is read at check time too: a malformed field is found by `fusion
      // check`, with its own file:line:column, before anything starts.
      const std::string& obs = p.getString("file");
      if (p.getString("source") == "rinex" && std::filesystem::is_regular_file(obs)) {
        try {
          const auto o = gnss::readRinexObs(obs);
          if (o.epochs.empty()) problems.push_back({"parameters.file", obs + ": no epochs"});
        } catch (const std::exception& e) {
          problems.push_back({"parameters.file", e.what()});
        }
      }
      return problems;
    };
    auto more = std::vector<ParamSpec>{
        ParamSpec::DoubleList("pos_std_m", {2, 2, 4})
            .size(3)
            .range(1e-6, 1e6)
            .withUnit("m")
            .doc("N E D standard deviations when the file has none"),
        ParamSpec::DoubleList("vel_std_mps", {0.1, 0.1, 0.2})
            .size(3)
            .range(1e-6, 1e6)
            .withUnit("m/s")
            .doc("N E D velocity standard deviations when the file has none"),
        ParamSpec::String("vertical_velocity", "down")
            .oneOf({"down", "up"})
            .doc("sign convention of the vel_d column (RTKLIB: up)"),
        ParamSpec::String("altitude", "ellipsoidal")
            .oneOf({"ellipsoidal", "msl"})
            .doc("what the alt column is; msl adds geoid_height_m"),
        ParamSpec::Double("geoid_height_m", 0.0)
            .range(-120, 100)
            .withUnit("m")
            .doc("geoid undulation N: h = H_msl + N"),
        ParamSpec::Bool("rtklib_quality", false)
            .doc("fix_type column holds RTKLIB Q (1 fix, 2 float, 5 single)"),
        ParamSpec::DoubleList("outages_s", {})
            .range(0, 1e9)
            .doc("replay, rinex: injected outages as start, duration pairs in s after the first "
                 "epoch"),
        ParamSpec::Double("max_altitude_m", 1e5)
            .range(1, 1e8)
            .withUnit("m")
            .doc("replay: a fix higher or deeper than this (ellipsoidal) is rejected as "
                 "implausible"),
        ParamSpec::Double("max_speed_mps", 2000)
            .range(1, 1e5)
            .withUnit("m/s")
            .doc("replay: a fix faster than this is rejected as implausible"),
        ParamSpec::String("navigation_file", "")
            .validatedBy([](const std::string& path) -> std::string {
              if (!std::filesystem::is_regular_file(path)) return "is not a file";
              try {
                const auto nav = gnss::readRinexNav(path);
                if (nav.gps.empty()) return "holds no GPS ephemeris";
              } catch (const std::exception& e) {
                return e.what();
              }
              return "";
            })
            .doc("rinex: RINEX 2.xx/3.0x GPS (or mixed) navigation file with the broadcast "
                 "ephemerides"),
        ParamSpec::String("ionosphere", "klobuchar")
            .oneOf({"klobuchar", "dual_frequency", "none"})
            .doc("rinex: broadcast Klobuchar model on L1, or the ionosphere-free L1/L2 "
                 "combination (needs both pseudoranges)"),
        ParamSpec::String("troposphere", "saastamoinen")
            .oneOf({"saastamoinen", "none"})
            .doc("rinex: troposphere model (Saastamoinen, standard atmosphere)"),
        ParamSpec::Double("elevation_mask_deg", 15.0)
            .range(0, 90)
            .withUnit("deg")
            .doc("rinex: satellites below are not used"),
        ParamSpec::Double("code_sigma_floor_m", 0.3)
            .range(1e-3, 100)
            .withUnit("m")
            .doc("rinex: pseudorange noise, sigma(el)^2 = floor^2 + elevation_term^2 / sin(el)"),
        ParamSpec::Double("code_sigma_elevation_m", 0.3)
            .range(0, 100)
            .withUnit("m")
            .doc("rinex: elevation term of the pseudorange noise"),
        ParamSpec::Double("range_rate_sigma_mps", 0.1)
            .range(1e-4, 100)
            .withUnit("m/s")
            .doc("rinex: Doppler range-rate noise at zenith (scales with elevation as the "
                 "pseudorange's)"),
        ParamSpec::Bool("raim", true)
            .doc("rinex: chi-square residual test with exclusion of one satellite"),
        ParamSpec::Double("raim_false_alarm_probability", 1e-3)
            .range(1e-9, 0.5)
            .doc("rinex: per-epoch false-alarm probability of the residual test"),
        ParamSpec::Double("max_gdop", 30.0)
            .range(1, 1e6)
            .doc("rinex: epochs with a larger GDOP give no fix"),
        ParamSpec::Int("leap_seconds", -1)
            .range(-1, 100)
            .withUnit("s")
            .doc("rinex: GPST - UTC for the stamps on the common (UTC) time base; -1 = the "
                 "navigation file's LEAP SECONDS"),
        ParamSpec::String("time_base", "utc")
            .oneOf({"utc", "gpst"})
            .doc("rinex: stamps in ns since 1970 on UTC (GPST minus the leap seconds) or on GPST"),
    };
    s.params.insert(s.params.end(), more.begin(), more.end());
    s.topics = {
        {"out", Direction::kPublish, runtime::WireTraits<msg::GnssFix>::name, "gnss",
         QosRole::kSensor, "GNSS fixes (antenna position, NED velocity)"},
        {"raw", Direction::kPublish, runtime::WireTraits<msg::GnssRaw>::name, "gnss_raw",
         QosRole::kSensor, "rinex: raw measurements per satellite with the satellites' states"}};
    return s;
  }

  void configure() override {
    configureCommon("gnss");
    const auto& p = params();
    out_ = advertise<msg::GnssFix>("out");
    const auto& ps = p.getDoubleList("pos_std_m");
    const auto& vs = p.getDoubleList("vel_std_mps");
    pos_std_ = Eigen::Vector3d(ps[0], ps[1], ps[2]);
    vel_std_ = Eigen::Vector3d(vs[0], vs[1], vs[2]);
    up_ = p.getString("vertical_velocity") == "up";
    alt_offset_ = p.getString("altitude") == "msl" ? p.getDouble("geoid_height_m") : 0.0;
    rtklib_q_ = p.getBool("rtklib_quality");
    max_alt_ = p.getDouble("max_altitude_m");
    max_speed_ = p.getDouble("max_speed_mps");
    const auto& o = p.getDoubleList("outages_s");
    if (o.size() % 2)
      throw estimation::ConfigError(name() + ".parameters.outages_s", "needs start, duration pairs",
                                    std::to_string(o.size()) + " values");
    for (std::size_t i = 0; i + 1 < o.size(); i += 2)
      outages_.push_back({std::llround(o[i] * 1e9), std::llround((o[i] + o[i + 1]) * 1e9)});
    if (source() == "rinex") {
      configureRinex();
    } else if (source() == "sim") {
      const scenario::Scenario sc = scenario::loadScenarioFile(p.getString("scenario"));
      sim_.emplace(sc.trajectory, sc.gnss);
      sim_trajectory_ = sc.trajectory;
      length_ns_ = sim::Trajectory(sc.trajectory).durationNs();
      logFaults(sim_->faults());
      if (sc.gnss.constellation.enabled) configureConstellation(sc.gnss);
    } else {
      const auto& units = p.getMap("units");
      auto unit = [&](const char* q, const char* def) {
        return unitFactor(q, units.count(q) ? units.at(q) : def);
      };
      const double fa = unit("angle", "deg"), fl = unit("length", "m"), fv = unit("speed", "m/s");
      std::map<std::string, std::string> native = {
          {"lat", "lat_deg"},       {"lon", "lon_deg"},       {"alt", "alt_m"},
          {"vel_n", "vel_n_mps"},   {"vel_e", "vel_e_mps"},   {"vel_d", "vel_d_mps"},
          {"std_n", "std_n_m"},     {"std_e", "std_e_m"},     {"std_d", "std_d_m"},
          {"std_vn", "std_vn_mps"}, {"std_ve", "std_ve_mps"}, {"std_vd", "std_vd_mps"},
          {"fix_type", "fix_type"}, {"num_sats", "num_sats"}};
      std::map<std::string, double> f = {
          {"lat", fa},    {"lon", fa},    {"alt", fl},     {"vel_n", fv},  {"vel_e", fv},
          {"vel_d", fv},  {"std_n", fl},  {"std_e", fl},   {"std_d", fl},  {"std_vn", fv},
          {"std_ve", fv}, {"std_vd", fv}, {"fix_type", 1}, {"num_sats", 1}};
      table_ = openTable("gnss.csv", kFields, native, f,
                         {"vel_n", "vel_e", "vel_d", "std_n", "std_e", "std_d", "std_vn", "std_ve",
                          "std_vd", "fix_type", "num_sats"});
    }
  }

 private:
  void configureRinex() {
    const auto& p = params();
    raw_ = advertise<msg::GnssRaw>("raw");
    raw_readers_expected_ = rawReadersExpected();
    const std::string obs_path = p.getString("file"), nav_path = p.getString("navigation_file");
    try {
      obs_ = gnss::readRinexObs(obs_path);
      nav_ = gnss::readRinexNav(nav_path);
    } catch (const gnss::RinexError& e) {
      throw estimation::ConfigError(name() + ".parameters.file", e.what(), obs_path);
    }
    if (nav_.gps.empty())
      throw estimation::ConfigError(name() + ".parameters.navigation_file",
                                    "holds no GPS ephemeris", nav_path);
    const auto leap = p.getInt("leap_seconds");
    if (p.getString("time_base") == "gpst") {
      leap_ = 0;
    } else if (leap >= 0) {
      leap_ = static_cast<int>(leap);
    } else if (nav_.leap_seconds) {
      leap_ = *nav_.leap_seconds;
    } else {
      throw estimation::ConfigError(name() + ".parameters.leap_seconds",
                                    "the navigation file has no LEAP SECONDS line: set "
                                    "leap_seconds (GPST - UTC, 18 since 2017) or time_base gpst",
                                    nav_path);
    }
    time_offset_ns_ = std::llround(p.getDouble("time_offset_s") * 1e9);
    const std::string iono = p.getString("ionosphere");
    spp_.ionosphere = iono == "klobuchar"        ? gnss::IonosphereModel::kKlobuchar
                      : iono == "dual_frequency" ? gnss::IonosphereModel::kDualFrequency
                                                 : gnss::IonosphereModel::kNone;
    if (spp_.ionosphere == gnss::IonosphereModel::kKlobuchar && !nav_.klobuchar.valid)
      throw estimation::ConfigError(name() + ".parameters.ionosphere",
                                    "klobuchar needs the navigation file's ION ALPHA/BETA (or "
                                    "GPSA/GPSB) lines, which it has not: use dual_frequency or "
                                    "none",
                                    nav_path);
    spp_.troposphere = p.getString("troposphere") == "saastamoinen"
                           ? gnss::TroposphereModel::kSaastamoinen
                           : gnss::TroposphereModel::kNone;
    spp_.elevation_mask_rad = p.getDouble("elevation_mask_deg") * M_PI / 180.0;
    spp_.code_sigma_floor_m = p.getDouble("code_sigma_floor_m");
    spp_.code_sigma_elevation_m = p.getDouble("code_sigma_elevation_m");
    spp_.range_rate_sigma_mps = p.getDouble("range_rate_sigma_mps");
    spp_.raim = p.getBool("raim");
    spp_.raim_false_alarm_probability = p.getDouble("raim_false_alarm_probability");
    spp_.max_gdop = p.getDouble("max_gdop");
    const auto& a = obs_.header.approx_position_ecef_m;
    if (std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]))
      seed_ = Eigen::Vector3d(a[0], a[1], a[2]);
    if (obs_.epochs.size() >= 2)
      length_ns_ = std::llround(obs_.epochs.back().time.minus(obs_.epochs.front().time) * 1e9);
    std::string skipped;
    for (const auto& [code, n] : obs_.skipped.observables)
      skipped += " " + code + " (" + std::to_string(n) + ")";
    log().info("rinex: ", obs_.epochs.size(), " epochs of ", obs_.header.marker_name, " (RINEX ",
               obs_.header.version, "), ", nav_.gps.size(),
               " GPS ephemerides; skipped: ", obs_.skipped.other_system_satellites,
               " satellite records of other systems, ", obs_.skipped.event_records,
               " event records, ", nav_.other_system_records,
               " navigation records of other systems, observables not used:",
               skipped.empty() ? std::string(" none") : skipped);
    every(0.25, [this] {
      counter("fixes") = fixes_.load();
      counter("epochs_without_fix") = no_fix_.load();
      counter("raim_excluded") = raim_excluded_.load();
      counter("raim_failed") = raim_failed_.load();
      counter("raim_unavailable") = raim_unavailable_.load();
    });
  }

  void configureConstellation(const sim::GnssSimConfig& g) {
    sc_gnss_ = g;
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
    sky_.emplace(cc);
    nav_ = sky_->navigation();
    raw_ = advertise<msg::GnssRaw>("raw");
    raw_readers_expected_ = rawReadersExpected();
    // The simulated measurements have no atmosphere and exact orbits and clocks: the solver's
    // weights are the simulated noise.
    spp_.ionosphere = gnss::IonosphereModel::kNone;
    spp_.troposphere = gnss::TroposphereModel::kNone;
    spp_.ura_in_weights = false;
    spp_.code_sigma_floor_m = k.code_sigma_m;
    spp_.code_sigma_elevation_m = 0.0;
    spp_.code_bias_sigma_m = 0.0;
    spp_.range_rate_sigma_mps = k.range_rate_sigma_mps;
    spp_.elevation_mask_rad = k.elevation_mask_rad;
    seed_ = nav::wgs84::geodeticToEcef(sim::Trajectory(sim_trajectory_).at(0).pos);
    log().info("constellation: ", nav_.gps.size(),
               " satellites (Walker 24/6/1), pseudorange sigma ", k.code_sigma_m, " m, range rate ",
               k.range_rate_sigma_mps, " m/s; ", k.few_satellites.size(),
               " window(s) of few satellites");
    every(0.25, [this] {
      counter("fixes") = fixes_.load();
      counter("epochs_without_fix") = no_fix_.load();
      counter("raim_excluded") = raim_excluded_.load();
      counter("raim_failed") = raim_failed_.load();
      counter("raim_unavailable") = raim_unavailable_.load();
    });
  }

  // The injected outages (outages_s, after the first epoch): true when t_ns falls in one (the
  // epoch is dropped and counted); logs where each starts and ends.
  bool droppedByOutage(int64_t t_ns) {
    if (first_fix_ns_ < 0) first_fix_ns_ = t_ns;
    bool out = false;
    for (const auto& [a, b] : outages_)
      out = out || (t_ns - first_fix_ns_ >= a && t_ns - first_fix_ns_ < b);
    if (out != in_outage_) {
      in_outage_ = out;
      log().info(out ? "injected outage: fixes dropped from t = " : "outage over at t = ",
                 std::to_string(t_ns * 1e-9), " s");
    }
    if (out) ++dropped_outage_;
    return out;
  }

  bool produceRinex(int64_t* available_ns) {
    for (;;) {
      if (next_epoch_ >= obs_.epochs.size()) return false;
      const gnss::ObsEpoch& e = obs_.epochs[next_epoch_++];
      const int64_t rx_ns = e.time.unixUtcNs(leap_) + time_offset_ns_;
      if (droppedByOutage(rx_ns)) continue;
      solveEpoch(e, rx_ns, obs_path_line(e));
      *available_ns = rx_ns;
      return true;
    }
  }

  // One receiver epoch: the single-point solution (the fix, when valid) and the raw record.
  // rx_ns: the epoch on the common time base as the receiver's clock stamped it.
  void solveEpoch(const gnss::ObsEpoch& e, int64_t rx_ns, const std::string& where) {
    sol_ = gnss::solveSpp(e, nav_, spp_, seed_);
    raw_week_ = e.time.week;
    raw_tow_ = e.time.tow_s;
    raw_stamp_ns_ = rx_ns;
    if (sol_.raim == gnss::RaimResult::kExcluded) {
      ++raim_excluded_;
      log().info("RAIM excluded G", sol_.excluded_prn, " at GPST ", e.time.tow_s, " s (chi-square ",
                 sol_.raim_chi_square_before, " over ", sol_.chi_square_threshold, ")");
    }
    if (sol_.raim == gnss::RaimResult::kFailed) ++raim_failed_;
    if (sol_.raim == gnss::RaimResult::kUnavailable) ++raim_unavailable_;
    if (sol_.valid) {
      seed_ = sol_.position_ecef_m;
      ++fixes_;
      // The fix is at the true reception time: the receiver's stamp minus its clock bias.
      t_ns_ = rx_ns - std::llround(sol_.clock_bias_m / gnss::kSpeedOfLight_mps * 1e9);
      const auto g = nav::wgs84::ecefToGeodetic(sol_.position_ecef_m);
      lat_ = g.lat_rad * 180 / M_PI;
      lon_ = g.lon_rad * 180 / M_PI;
      alt_ = g.h_m;
      full_pos_cov_ = sol_.positionCovarianceNed();
      if (sol_.velocity_valid) {
        vel_ = sol_.velocityNed();
        full_vel_cov_ = sol_.velocityCovarianceNed();
      } else {
        vel_.setConstant(NAN);
        full_vel_cov_.setZero();
      }
      fix_ = 1;
      sats_ = sol_.satellites_used;
    } else {
      const auto n = ++no_fix_;
      if (n <= 20 || n % 100 == 0)
        log().warn("no fix at GPST week ", e.time.week, " ", e.time.tow_s, " s (", where,
                   "): ", sol_.problem,
                   n == 20 ? " (further epochs without a fix are counted in epochs_without_fix, "
                             "every 100th logged)"
                           : "");
    }
  }

  // A scenario with a constellation: the receiver's epochs along the true trajectory (its sample
  // times, latency and outages from the scenario), solved like a RINEX epoch.
  bool produceConstellation(int64_t* available_ns) {
    sim::GnssSample s;
    sim::TruthState truth;
    if (!sim_->next(s, &truth)) return false;
    const Eigen::Matrix3d C = truth.q_nb.toRotationMatrix();
    const Eigen::Vector3d lever = sc_gnss_.lever_arm_b_m;
    const auto ant = nav::wgs84::nedToGeodetic(C * lever, truth.pos);
    const Eigen::Vector3d r_e = nav::wgs84::geodeticToEcef(ant);
    const Eigen::Matrix3d C_en =
        nav::wgs84::nedFromEcefRotation(ant.lat_rad, ant.lon_rad).transpose();
    const Eigen::Vector3d v_e = C_en * (truth.v_n + C * truth.w_nb_b.cross(lever));
    const double t_s = static_cast<double>(s.t_ns) * 1e-9;
    const int limit = sc_gnss_.constellation.limitAt(t_s);
    if (limit != last_limit_) {
      log().info(limit < 0 ? std::string("all satellites in view again")
                           : "only the " + std::to_string(limit) + " highest satellites in view",
                 " from t = ", t_s, " s");
      last_limit_ = limit;
    }
    const gnss::ObsEpoch e = sky_->measure(t_s, r_e, v_e, limit);
    const int64_t rx_ns =
        s.t_ns + std::llround(sky_->clockBias_m() / gnss::kSpeedOfLight_mps * 1e9);
    solveEpoch(e, rx_ns, "scenario t = " + std::to_string(t_s) + " s");
    *available_ns = s.available_ns + (rx_ns - s.t_ns);
    return true;
  }

  std::string obs_path_line(const gnss::ObsEpoch& e) const {
    return params().getString("file") + ":" + std::to_string(e.line);
  }

  void publishRinex() {
    raw_msg_.header().stamp_ns(raw_stamp_ns_);
    raw_msg_.header().frame_id("antenna");
    raw_msg_.gps_week(static_cast<uint32_t>(raw_week_));
    raw_msg_.gps_tow_s(raw_tow_);
    auto& sats = raw_msg_.satellites();
    sats.clear();
    for (const auto& s : sol_.satellites) {
      if (s.use == gnss::SatelliteUse::kNoEphemeris || s.use == gnss::SatelliteUse::kUnhealthy ||
          s.use == gnss::SatelliteUse::kNoPseudorange)
        continue;
      msg::GnssSatellite m;
      m.system('G');
      m.prn(static_cast<uint8_t>(s.prn));
      m.pseudorange_m(s.pseudorange_m);
      m.pseudorange_variance_m2(s.sigma_m * s.sigma_m);
      m.range_rate_mps(s.range_rate_mps);
      const double rr_sigma = spp_.range_rate_sigma_mps;
      m.range_rate_variance_m2ps2(rr_sigma * rr_sigma);
      m.cn0_dbhz(s.cn0_dbhz);
      m.sat_range_variance_m2(s.state.position_variance_m2);
      m.sat_position_ecef_m().x(s.state.position_ecef_m.x());
      m.sat_position_ecef_m().y(s.state.position_ecef_m.y());
      m.sat_position_ecef_m().z(s.state.position_ecef_m.z());
      m.sat_velocity_ecef_mps().x(s.state.velocity_ecef_mps.x());
      m.sat_velocity_ecef_mps().y(s.state.velocity_ecef_mps.y());
      m.sat_velocity_ecef_mps().z(s.state.velocity_ecef_mps.z());
      m.sat_clock_bias_m(s.state.clock_bias_s * gnss::kSpeedOfLight_mps);
      m.sat_clock_drift_mps(s.state.clock_drift_sps * gnss::kSpeedOfLight_mps);
      m.group_delay_m(s.group_delay_m);
      m.ionosphere_m(s.ionosphere_m);
      m.troposphere_m(s.troposphere_m);
      m.elevation_deg(s.elevation_rad * 180 / M_PI);
      m.azimuth_deg(s.azimuth_rad * 180 / M_PI);
      m.used_in_fix(sol_.valid && s.use == gnss::SatelliteUse::kUsed);
      sats.push_back(m);
    }
    raw_.publish(raw_msg_);
    if (sol_.valid) publishFix(&full_pos_cov_, &full_vel_cov_);
  }

  bool produce(int64_t* available_ns) override {
    if (source() == "rinex") return produceRinex(available_ns);
    if (sky_) return produceConstellation(available_ns);
    for (;;) {
      if (sim_) {
        sim::GnssSample s;
        if (!sim_->next(s)) return false;
        if (s.fault != last_fault_) {
          if (!s.fault.empty())
            log().info("injected gnss fault '", s.fault, "' at t = ", s.t_ns * 1e-9, " s");
          last_fault_ = s.fault;
        }
        t_ns_ = s.t_ns;
        lat_ = s.pos.lat_rad * 180 / M_PI;
        lon_ = s.pos.lon_rad * 180 / M_PI;
        alt_ = s.pos.h_m;
        vel_ = s.v_n;
        pstd_ = s.pos_std_m;
        vstd_ = s.vel_std_mps;
        fix_ = 1;
        sats_ = 12;
        *available_ns = s.available_ns;
        return true;
      }
      if (!nextRow(*table_, t_ns_, row_)) return false;
      if (droppedByOutage(t_ns_)) continue;
      const std::string where = table_->path() + ":" + std::to_string(table_->line());
      lat_ = row_[0];
      lon_ = row_[1];
      alt_ = row_[2] + alt_offset_;
      if (!std::isfinite(lat_) || !std::isfinite(lon_) || !std::isfinite(alt_) ||
          std::abs(lat_) > 90 || std::abs(lon_) > 360) {
        reject("bad_position", where + ": position not finite or out of range");
        continue;
      }
      vel_ = Eigen::Vector3d(row_[3], row_[4], up_ ? -row_[5] : row_[5]);
      if (!vel_.allFinite()) vel_.setConstant(NAN);  // no velocity in this fix
      if (std::abs(alt_) > max_alt_ || (vel_.allFinite() && vel_.norm() > max_speed_)) {
        reject("implausible", where + ": height " + std::to_string(alt_) + " m or speed " +
                                  std::to_string(vel_.allFinite() ? vel_.norm() : 0.0) +
                                  " m/s beyond max_altitude_m / max_speed_mps");
        continue;
      }
      bool bad_std = false;
      for (int i = 0; i < 3; ++i) {
        const double sp = row_[static_cast<std::size_t>(6 + i)];
        const double sv = row_[static_cast<std::size_t>(9 + i)];
        if ((std::isfinite(sp) && sp < 0) || (std::isfinite(sv) && sv < 0) || std::isinf(sp) ||
            std::isinf(sv))
          bad_std = true;
        pstd_[i] = std::isfinite(sp) && sp > 0 ? sp : pos_std_[i];
        vstd_[i] = std::isfinite(sv) && sv > 0 ? sv : vel_std_[i];
      }
      if (bad_std) {
        reject("bad_variance", where + ": negative or infinite standard deviation");
        continue;
      }
      const double q = row_[12];
      fix_ = !std::isfinite(q) ? 1
             : rtklib_q_       ? (q == 1   ? 3
                                  : q == 2 ? 2
                                           : 1)
                               : static_cast<int>(q);
      sats_ = std::isfinite(row_[13]) ? static_cast<int>(row_[13]) : 0;
      *available_ns = t_ns_;
      return true;
    }
  }
  void publishPrepared() override {
    if (source() == "rinex" || sky_) {
      publishRinex();
      return;
    }
    publishFix(nullptr, nullptr);
  }
  bool closePublisher(int64_t timeout_ns) override {
    const bool raw_drained = source() == "rinex" || sky_ ? raw_.close(timeout_ns) : true;
    return out_.close(timeout_ns) && raw_drained;
  }
  bool drainPublisher(int64_t timeout_ns) override {
    const bool raw_drained = source() == "rinex" || sky_ ? raw_.drain(timeout_ns) : true;
    return out_.drain(timeout_ns) && raw_drained;
  }
  // A data-paced replay is lossless on both of its topics: without flow control on the raw one
  // its epochs outran a reader in another process (a recorder there lost 72 % of them).
  void setFlowControl() override {
    out_.flowControl();
    if (source() == "rinex" || sky_) raw_.flowControl();
  }
  // Streaming starts when the fixes' readers matched; the raw topic's readers must have matched
  // too when the launch file has any (else a reader in another process misses the first epochs
  // of a fast replay: a recorder there lost 64 % of them).
  int publisherMatched() const override {
    if (!(source() == "rinex" || sky_) || raw_readers_expected_ == 0) return out_.matched();
    return raw_.matched() >= raw_readers_expected_ ? out_.matched() : 0;
  }
  // How many components of the launch file read the raw topic: those that subscribe to it (a
  // synchronizer only when its `streams` name gnss_raw) and the recorders recording it.
  int rawReadersExpected() const {
    const auto* b = launchConfig().components.at(name()).topic("raw");
    if (!b) return 0;
    int n = 0;
    for (const auto& [inst, cc] : launchConfig().components) {
      if (inst == name()) continue;
      if (cc.type == "recorder") {
        const std::string rec = cc.params.getString("record");
        bool records = rec == "all";
        for (const auto& t : runtime::splitList(rec))
          records = records || runtime::resolveTopic(t, launchConfig().vehicle, inst) == b->topic;
        n += records;
        continue;
      }
      for (const auto& t : cc.topics) {
        if (t.direction != Direction::kSubscribe || t.topic != b->topic) continue;
        if (cc.type == "synchronizer") {
          const auto st = runtime::splitList(cc.params.getString("streams"));
          if (std::find(st.begin(), st.end(), "gnss_raw") == st.end()) continue;
        }
        ++n;
        break;
      }
    }
    return n;
  }
  uint64_t flowTimeouts() const override {
    return out_.flowTimeouts() + (source() == "rinex" || sky_ ? raw_.flowTimeouts() : 0);
  }
  /// Publishes the prepared fix; full covariances when given, else the diagonal of the stds.
  void publishFix(const Eigen::Matrix3d* pos_cov, const Eigen::Matrix3d* vel_cov) {
    msg_.header().stamp_ns(t_ns_);
    msg_.header().frame_id("antenna");
    msg_.lat_deg(lat_);
    msg_.lon_deg(lon_);
    msg_.alt_m(alt_);
    msg_.velocity_ned_mps().x(vel_.x());
    msg_.velocity_ned_mps().y(vel_.y());
    msg_.velocity_ned_mps().z(vel_.z());
    std::array<double, 9> cp{}, cv{};
    for (int i = 0; i < 3; ++i) {
      cp[static_cast<std::size_t>(4 * i)] = pstd_[i] * pstd_[i];
      cv[static_cast<std::size_t>(4 * i)] = vstd_[i] * vstd_[i];
    }
    if (pos_cov && vel_cov)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          cp[static_cast<std::size_t>(3 * r + c)] = (*pos_cov)(r, c);
          cv[static_cast<std::size_t>(3 * r + c)] = (*vel_cov)(r, c);
        }
    msg_.position_covariance_ned(cp);
    msg_.velocity_covariance_ned(cv);
    msg_.fix_type(static_cast<uint8_t>(fix_));
    msg_.num_sats(static_cast<uint8_t>(sats_));
    out_.publish(msg_);
  }
  msg::GnssFix msg_;
  Eigen::Vector3d pos_std_, vel_std_, vel_, pstd_, vstd_;
  bool up_ = false, rtklib_q_ = false;
  double alt_offset_ = 0, lat_ = 0, lon_ = 0, alt_ = 0, max_alt_ = 1e5, max_speed_ = 2000;
  int fix_ = 0, sats_ = 0;
  std::string last_fault_;
  std::vector<std::pair<int64_t, int64_t>> outages_;  // [start, end) after the first fix, ns
  int64_t first_fix_ns_ = -1, dropped_outage_ = 0;
  bool in_outage_ = false;
  std::optional<sim::GnssSim> sim_;
  std::unique_ptr<sensorlog::TableReader> table_;
  std::vector<double> row_;
  int64_t t_ns_ = 0;
  // source sim with a constellation
  std::optional<gnss::ConstellationSim> sky_;
  sim::GnssSimConfig sc_gnss_;
  sim::TrajectoryConfig sim_trajectory_;
  int last_limit_ = -1;
  int raw_readers_expected_ = 0;
  // source rinex
  runtime::Publisher<msg::GnssRaw> raw_;
  msg::GnssRaw raw_msg_;
  gnss::RinexObs obs_;
  gnss::RinexNav nav_;
  gnss::SppConfig spp_;
  gnss::SppSolution sol_;
  Eigen::Vector3d seed_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d full_pos_cov_ = Eigen::Matrix3d::Zero(), full_vel_cov_ = Eigen::Matrix3d::Zero();
  std::size_t next_epoch_ = 0;
  int leap_ = 0, raw_week_ = 0;
  double raw_tow_ = 0;
  int64_t raw_stamp_ns_ = 0, time_offset_ns_ = 0;
  std::atomic<int64_t> fixes_{0}, no_fix_{0}, raim_excluded_{0}, raim_failed_{0},
      raim_unavailable_{0};

 public:
  void stop() override {
    StreamDriver::stop();
    if (source() == "rinex" || sky_) {
      counter("fixes") = fixes_.load();
      counter("epochs_without_fix") = no_fix_.load();
      counter("raim_excluded") = raim_excluded_.load();
      counter("raim_failed") = raim_failed_.load();
      counter("raim_unavailable") = raim_unavailable_.load();
    }
    if ((source() == "rinex" || sky_) && !streaming() && no_fix_.load() > 0 && fixes_.load() == 0 &&
        !no_fix_reported_) {
      no_fix_reported_ = true;
      setProblem("no fix", std::string("gnss: the ") +
                               (sky_ ? "simulated receiver" : "RINEX replay") +
                               " ended without a single fix (" + std::to_string(no_fix_.load()) +
                               " epochs without one; see the warnings above)");
    }
  }

 private:
  bool no_fix_reported_ = false;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::GnssDriver;
FUSION_REGISTER_COMPONENT("gnss", GnssDriver)
