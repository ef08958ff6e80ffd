// gnss: the GNSS receiver driver. Sources: sim (a scenario's receiver, with latency, outages and
// injected faults, each logged when it starts; with a constellation, its own single-point
// solution of simulated pseudoranges), replay (a sensor-log folder's gnss.csv, or any table such
// as RTKLIB's .pos through a column mapping) or rinex (a RINEX observation file and a GPS
// navigation file: its own single-point solution, core/gnss). Publishes GnssFix with covariance;
// with rinex or a constellation also GnssRaw, the raw measurements per satellite. The schema is
// gnss_spec.cpp's, the conversions gnss_convert.cpp's.
#include <cmath>

#include "../common/driver.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/scenario/scenario.hpp"
#include "gnss_driver.hpp"

namespace fusion::components {
namespace {

using namespace gnss_driver;  // NOLINT: the driver's own helpers

class GnssDriver : public PublishingDriver<msg::GnssFix> {
 public:
  static runtime::ComponentSpec describe() { return gnss_driver::describe(); }

  void configure() override {
    configureCommon("gnss");
    const auto& p = params();
    out_ = advertise<msg::GnssFix>("out");
    rows_ = rowOptions(p);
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
      table_ = openTable("gnss.csv", fields(), nativeColumns(),
                         siFactors(unit("angle", "deg"), unit("length", "m"), unit("speed", "m/s")),
                         {"vel_n", "vel_e", "vel_d", "std_n", "std_e", "std_d", "std_vn", "std_ve",
                          "std_vd", "fix_type", "num_sats"});
    }
  }

  void stop() override {
    StreamDriver::stop();
    if (!raw_source()) return;
    copySolverCounters();
    if (!streaming() && no_fix_.load() > 0 && fixes_.load() == 0 && !no_fix_reported_) {
      no_fix_reported_ = true;
      setProblem("no fix", std::string("gnss: the ") +
                               (sky_ ? "simulated receiver" : "RINEX replay") +
                               " ended without a single fix (" + std::to_string(no_fix_.load()) +
                               " epochs without one; see the warnings above)");
    }
  }

 private:
  bool raw_source() const { return source() == "rinex" || sky_.has_value(); }
  void startRaw() {
    raw_ = advertise<msg::GnssRaw>("raw");
    raw_readers_expected_ = rawReadersExpected(launchConfig(), name());
    every(0.25, [this] { copySolverCounters(); });
  }
  void copySolverCounters() {
    counter("fixes") = fixes_.load();
    counter("epochs_without_fix") = no_fix_.load();
    counter("raim_excluded") = raim_excluded_.load();
    counter("raim_failed") = raim_failed_.load();
    counter("raim_unavailable") = raim_unavailable_.load();
  }

  void configureRinex() {
    const auto& p = params();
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
    const RinexSettings r = rinexSettings(p, nav_, name());
    spp_ = r.spp;
    leap_ = r.leap_seconds;
    time_offset_ns_ = r.time_offset_ns;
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
    startRaw();
  }

  void configureConstellation(const sim::GnssSimConfig& g) {
    sc_gnss_ = g;
    sky_.emplace(constellationConfig(g));
    nav_ = sky_->navigation();
    spp_ = constellationSpp(g);
    seed_ = nav::wgs84::geodeticToEcef(sim::Trajectory(sim_trajectory_).at(0).pos);
    const auto& k = g.constellation;
    log().info("constellation: ", nav_.gps.size(),
               " satellites (Walker 24/6/1), pseudorange sigma ", k.code_sigma_m, " m, range rate ",
               k.range_rate_sigma_mps, " m/s; ", k.few_satellites.size(),
               " window(s) of few satellites");
    startRaw();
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
    return out;
  }

  // One receiver epoch: the single-point solution (the fix, when valid) and the raw record.
  // rx_ns: the epoch on the common time base as the receiver's clock stamped it.
  void solveEpoch(const gnss::ObsEpoch& e, int64_t rx_ns, const std::string& where) {
    sol_ = gnss::solveSpp(e, nav_, spp_, seed_);
    fillRaw(raw_msg_, sol_, e.time.week, e.time.tow_s, rx_ns, spp_.range_rate_sigma_mps);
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
      fix_ = fixFromSolution(sol_, rx_ns);
      return;
    }
    const auto n = ++no_fix_;
    if (n <= 20 || n % 100 == 0)
      log().warn("no fix at GPST week ", e.time.week, " ", e.time.tow_s, " s (", where,
                 "): ", sol_.problem,
                 n == 20 ? " (further epochs without a fix are counted in epochs_without_fix, "
                           "every 100th logged)"
                         : "");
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
    const gnss::ObsEpoch e = sky_->measure(t_s, nav::wgs84::geodeticToEcef(ant), v_e, limit);
    const int64_t rx_ns =
        s.t_ns + std::llround(sky_->clockBias_m() / gnss::kSpeedOfLight_mps * 1e9);
    solveEpoch(e, rx_ns, "scenario t = " + std::to_string(t_s) + " s");
    *available_ns = s.available_ns + (rx_ns - s.t_ns);
    return true;
  }

  bool produce(int64_t* available_ns) override {
    if (sky_) return produceConstellation(available_ns);
    for (;;) {
      if (source() == "rinex") {
        if (next_epoch_ >= obs_.epochs.size()) return false;
        const gnss::ObsEpoch& e = obs_.epochs[next_epoch_++];
        const int64_t rx_ns = e.time.unixUtcNs(leap_) + time_offset_ns_;
        if (droppedByOutage(rx_ns)) continue;
        solveEpoch(e, rx_ns, params().getString("file") + ":" + std::to_string(e.line));
        *available_ns = rx_ns;
        return true;
      }
      if (sim_) {
        sim::GnssSample s;
        if (!sim_->next(s)) return false;
        if (s.fault != last_fault_) {
          if (!s.fault.empty())
            log().info("injected gnss fault '", s.fault, "' at t = ", s.t_ns * 1e-9, " s");
          last_fault_ = s.fault;
        }
        fix_ = Fix{s.t_ns,
                   s.pos.lat_rad * 180 / M_PI,
                   s.pos.lon_rad * 180 / M_PI,
                   s.pos.h_m,
                   s.v_n,
                   s.pos_std_m.cwiseAbs2().asDiagonal(),
                   s.vel_std_mps.cwiseAbs2().asDiagonal(),
                   1,
                   12};
        *available_ns = s.available_ns;
        return true;
      }
      int64_t t_ns = 0;
      if (!nextRow(*table_, t_ns, row_)) return false;
      if (droppedByOutage(t_ns)) continue;
      std::string why;
      const std::string reason = fixFromRow(
          row_, t_ns, rows_, table_->path() + ":" + std::to_string(table_->line()), &fix_, &why);
      if (!reason.empty()) {
        reject(reason, why);
        continue;
      }
      *available_ns = t_ns;
      return true;
    }
  }
  void publishPrepared() override {
    if (raw_source()) raw_.publish(raw_msg_);
    if (!raw_source() || sol_.valid) {
      fillFix(msg_, fix_);
      out_.publish(msg_);
    }
  }
  bool closePublisher(int64_t timeout_ns) override {
    const bool raw_drained = raw_source() ? raw_.close(timeout_ns) : true;
    return out_.close(timeout_ns) && raw_drained;
  }
  bool drainPublisher(int64_t timeout_ns) override {
    const bool raw_drained = raw_source() ? raw_.drain(timeout_ns) : true;
    return out_.drain(timeout_ns) && raw_drained;
  }
  // A data-paced replay is lossless on both of its topics: without flow control on the raw one
  // its epochs outran a reader in another process (a recorder there lost 72 % of them).
  void setFlowControl() override {
    out_.flowControl();
    if (raw_source()) raw_.flowControl();
  }
  // Streaming starts when the fixes' readers matched; the raw topic's readers must have matched
  // too when the launch file has any (else a reader in another process misses the first epochs
  // of a fast replay: a recorder there lost 64 % of them).
  int publisherMatched() const override {
    if (!raw_source() || raw_readers_expected_ == 0) return out_.matched();
    return raw_.matched() >= raw_readers_expected_ ? out_.matched() : 0;
  }
  uint64_t flowTimeouts() const override {
    return out_.flowTimeouts() + (raw_source() ? raw_.flowTimeouts() : 0);
  }

  msg::GnssFix msg_;
  Fix fix_;  // the prepared fix
  RowOptions rows_;
  std::string last_fault_;
  std::vector<std::pair<int64_t, int64_t>> outages_;  // [start, end) after the first fix, ns
  int64_t first_fix_ns_ = -1;
  bool in_outage_ = false;
  std::optional<sim::GnssSim> sim_;
  std::unique_ptr<sensorlog::TableReader> table_;
  std::vector<double> row_;
  // source sim with a constellation
  std::optional<gnss::ConstellationSim> sky_;
  sim::GnssSimConfig sc_gnss_;
  sim::TrajectoryConfig sim_trajectory_;
  int last_limit_ = -1;
  // source rinex (and a constellation: its raw records and solutions)
  int raw_readers_expected_ = 0;
  runtime::Publisher<msg::GnssRaw> raw_;
  msg::GnssRaw raw_msg_;
  gnss::RinexObs obs_;
  gnss::RinexNav nav_;
  gnss::SppConfig spp_;
  gnss::SppSolution sol_;
  Eigen::Vector3d seed_ = Eigen::Vector3d::Zero();
  std::size_t next_epoch_ = 0;
  int leap_ = 0;
  int64_t time_offset_ns_ = 0;
  std::atomic<int64_t> fixes_{0}, no_fix_{0}, raim_excluded_{0}, raim_failed_{0},
      raim_unavailable_{0};
  bool no_fix_reported_ = false;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::GnssDriver;
FUSION_REGISTER_COMPONENT("gnss", GnssDriver)
