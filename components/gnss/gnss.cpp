// gnss: the GNSS receiver driver. Sources: sim (a scenario's receiver, with latency, outages and
// injected faults, each logged when it starts; with a constellation, its own single-point
// solution of simulated pseudoranges), replay (a sensor-log folder's gnss.csv, or any table such
// as RTKLIB's .pos through a column mapping) or rinex (a RINEX observation file and a GPS
// navigation file: its own single-point solution, core/gnss) or ros2 (sensor_msgs/NavSatFix
// from a ROS 2 driver, with its velocity from a TwistWithCovarianceStamped topic) or mcap (the
// same messages from an MCAP file, paired the same way, or a run.mcap's fusion/msg/GnssFix read
// as its gnss.csv would be). Publishes
// GnssFix with covariance; with rinex or a constellation also GnssRaw, the raw measurements per
// satellite. The schema is gnss_spec.cpp's, the conversions gnss_convert.cpp's.
#include "gnss_driver_class.hpp"

namespace fusion::components::gnss_driver {

void GnssDriver::configure() {
  configureCommon("gnss");
  const auto& p = params();
  out_ = advertise<msg::GnssFix>("out");
  rows_ = rowOptions(p);
  outages_ = EpochWindows(p.getDoubleList("outages_s"), 2, name() + ".parameters.outages_s");
  limits_ =
      EpochWindows(p.getDoubleList("few_satellites_s"), 3, name() + ".parameters.few_satellites_s");
  if (!p.getDoubleList("few_satellites_s").empty() && source() != "rinex" && source() != "ubx" &&
      source() != "rtcm3")
    throw estimation::ConfigError(name() + ".parameters.few_satellites_s",
                                  "needs a receiver's raw epochs (source rinex, ubx or rtcm3; a "
                                  "simulated sky has its scenario's few_satellites)",
                                  source());
  if (live()) {
    configureRos();
  } else if (source() == "mcap") {
    configureMcap();
  } else if (source() == "rinex") {
    configureRinex();
  } else if (receiver_source()) {
    configureReceiver();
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

void GnssDriver::stop() {
  StreamDriver::stop();
  if (!raw_source()) return;
  copySolverCounters();
  const SppReceiver::Counts c = rx_.counts();
  if (!streaming() && c.no_fix > 0 && c.fixes == 0 && !no_fix_reported_) {
    no_fix_reported_ = true;
    setProblem("no fix", std::string("gnss: the ") +
                             (sky_                ? "simulated receiver"
                              : source() == "ubx" ? "u-blox replay"
                                                  : "RINEX replay") +
                             " ended without a single fix (" + std::to_string(c.no_fix) +
                             " epochs without one; see the warnings above)");
  }
}

bool GnssDriver::raw_source() const {
  return source() == "rinex" || source() == "ubx" || source() == "rtcm3" || sky_.has_value();
}

void GnssDriver::startRaw() {
  raw_ = advertise<msg::GnssRaw>("raw");
  raw_readers_expected_ = rawReadersExpected(launchConfig(), name());
  every(0.25, [this] { copySolverCounters(); });
}

void GnssDriver::copySolverCounters() {
  const SppReceiver::Counts c = rx_.counts();
  counter("fixes") = c.fixes;
  counter("epochs_without_fix") = c.no_fix;
  counter("raim_excluded") = c.raim_excluded;
  counter("raim_failed") = c.raim_failed;
  counter("raim_unavailable") = c.raim_unavailable;
  if (stream_) {
    for (const auto& [k, v] : stream_->counts()) {
      if (k == "checksum" || k == "too_long" || k == "short_payload" || k == "crc" ||
          k == "bad_field" || k == "no_checksum" || k == "short_message")
        counter(source() + "_rejected_" + k) = static_cast<int64_t>(v);
      else if (k == "garbage_bytes")
        counter(source() + "_bytes_outside_frames") = static_cast<int64_t>(v);
      else if (k == "lnav_rejected_parity")
        counter(k) = static_cast<int64_t>(v);
    }
    counter("ephemerides_received") = static_cast<int64_t>(ephemerides_);
    if (bytes_) counter("reconnects") = static_cast<int64_t>(bytes_->reconnects());
  }
}

void GnssDriver::configureRinex() {
  const auto& p = params();
  const std::string obs_path = p.getString("file"), nav_path = p.getString("navigation_file");
  gnss::RinexNav nav;
  try {
    obs_ = gnss::readRinexObs(obs_path);
    nav = gnss::readRinexNav(nav_path);
  } catch (const gnss::RinexError& e) {
    throw estimation::ConfigError(name() + ".parameters.file", e.what(), obs_path);
  }
  if (nav.gps.empty())
    throw estimation::ConfigError(name() + ".parameters.navigation_file", "holds no GPS ephemeris",
                                  nav_path);
  const RinexSettings r = rinexSettings(p, nav, name());
  leap_ = r.leap_seconds;
  time_offset_ns_ = r.time_offset_ns;
  const auto& a = obs_.header.approx_position_ecef_m;
  Eigen::Vector3d seed = Eigen::Vector3d::Zero();
  if (std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]))
    seed = Eigen::Vector3d(a[0], a[1], a[2]);
  if (obs_.epochs.size() >= 2)
    length_ns_ = std::llround(obs_.epochs.back().time.minus(obs_.epochs.front().time) * 1e9);
  log().info(rinexSummary(obs_, nav));
  rx_.configure(std::move(nav), r.spp, seed);
  startRaw();
}

void GnssDriver::configureConstellation(const sim::GnssSimConfig& g) {
  sc_gnss_ = g;
  sky_.emplace(constellationConfig(g));
  rx_.configure(sky_->navigation(), constellationSpp(g),
                nav::wgs84::geodeticToEcef(sim::Trajectory(sim_trajectory_).at(0).pos));
  const auto& k = g.constellation;
  log().info("constellation: ", rx_.navigation().gps.size(),
             " satellites (Walker 24/6/1), pseudorange sigma ", k.code_sigma_m, " m, range rate ",
             k.range_rate_sigma_mps, " m/s; ", k.few_satellites.size(),
             " window(s) of few satellites");
  startRaw();
}

bool GnssDriver::droppedByOutage(int64_t t_ns) {
  bool changed = false;
  const bool out = outages_.at(t_ns, &changed) >= 0;
  if (changed)
    log().info(out ? "injected outage: fixes dropped from t = " : "outage over at t = ",
               std::to_string(t_ns * 1e-9), " s");
  return out;
}

void GnssDriver::solveEpoch(const gnss::ObsEpoch& e, int64_t rx_ns, const std::string& where) {
  bool changed = false;
  const int keep = limits_.at(rx_ns, &changed);
  if (changed)
    log().info(keep < 0 ? std::string("injected few satellites over: all of them again")
                        : "injected few satellites: only the " + std::to_string(keep) + " highest",
               " from t = ", std::to_string(rx_ns * 1e-9), " s");
  const EpochTexts texts = rx_.solve(e, rx_ns, where, keep);
  if (!texts.info.empty()) log().info(texts.info);
  if (!texts.warn.empty()) log().warn(texts.warn);
  if (rx_.solution().valid) fix_ = fixFromSolution(rx_.solution(), rx_ns);
}

bool GnssDriver::produceConstellation(int64_t* available_ns) {
  sim::GnssSample s;
  sim::TruthState truth;
  if (!sim_->next(s, &truth)) return false;
  Eigen::Vector3d r_e, v_e;
  antennaEcef(truth, sc_gnss_.lever_arm_b_m, &r_e, &v_e);
  const double t_s = static_cast<double>(s.t_ns) * 1e-9;
  const int limit = sc_gnss_.constellation.limitAt(t_s);
  if (limit != last_limit_) {
    log().info(limit < 0 ? std::string("all satellites in view again")
                         : "only the " + std::to_string(limit) + " highest satellites in view",
               " from t = ", t_s, " s");
    last_limit_ = limit;
  }
  const gnss::ObsEpoch e = sky_->measure(t_s, r_e, v_e, limit);
  const int64_t rx_ns = s.t_ns + std::llround(sky_->clockBias_m() / gnss::kSpeedOfLight_mps * 1e9);
  solveEpoch(e, rx_ns, "scenario t = " + std::to_string(t_s) + " s");
  *available_ns = s.available_ns + (rx_ns - s.t_ns);
  return true;
}

bool GnssDriver::produce(int64_t* available_ns) {
  if (sky_) return produceConstellation(available_ns);
  if (mcap_) return produceMcap(available_ns);
  if (stream_) return produceReceiver(available_ns);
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
      fix_ = fixFromSim(s);
      *available_ns = s.available_ns;
      return true;
    }
    int64_t t_ns = 0;
    if (!nextRow(*table_, t_ns, row_)) return false;
    if (droppedByOutage(t_ns)) continue;
    std::string why;
    const std::string reason = fixFromRow(row_, t_ns, rows_, table_->where(), &fix_, &why);
    if (!reason.empty()) {
      reject(reason, why);
      continue;
    }
    *available_ns = t_ns;
    return true;
  }
}

void GnssDriver::publishPrepared() {
  if (raw_source()) raw_.publish(rx_.raw());
  if (!raw_source() || rx_.solution().valid) {
    fillFix(msg_, mcap_ ? prepared_ : fix_);
    out_.publish(msg_);
  }
}

bool GnssDriver::closePublisher(int64_t timeout_ns) {
  const bool raw_drained = raw_source() ? raw_.close(timeout_ns) : true;
  return out_.close(timeout_ns) && raw_drained;
}

bool GnssDriver::drainPublisher(int64_t timeout_ns) {
  const bool raw_drained = raw_source() ? raw_.drain(timeout_ns) : true;
  return out_.drain(timeout_ns) && raw_drained;
}

void GnssDriver::setFlowControl() {
  out_.flowControl();
  if (raw_source()) raw_.flowControl();
}

int GnssDriver::publisherMatched() const {
  if (!raw_source() || raw_readers_expected_ == 0) return out_.matched();
  return raw_.matched() >= raw_readers_expected_ ? out_.matched() : 0;
}

}  // namespace fusion::components::gnss_driver

using fusion::components::gnss_driver::GnssDriver;
FUSION_REGISTER_COMPONENT("gnss", GnssDriver)
