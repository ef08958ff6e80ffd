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
#include <cmath>
#include <deque>

#include "../common/byte_source.hpp"
#include "../common/driver.hpp"
#include "../common/ros2_convert.hpp"
#include "../common/wire_eigen.hpp"
#include "fusion/gnss/receiver_stream.hpp"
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
    outages_ = EpochWindows(p.getDoubleList("outages_s"), 2, name() + ".parameters.outages_s");
    limits_ = EpochWindows(p.getDoubleList("few_satellites_s"), 3,
                           name() + ".parameters.few_satellites_s");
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

  void stop() override {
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

 private:
  // ---- source ros2 (on the strand) ----
  void configureRos() {
    const std::string topic = rosTopic();
    vel_tolerance_ns_ = std::llround(params().getDouble("velocity_tolerance_s") * 1e9);
    with_velocity_ = !params().getString("velocity_topic").empty();
    subscribeTopic<sensor_msgs::msg::NavSatFix>(
        topic, rosQos(),
        [this, topic](const sensor_msgs::msg::NavSatFix& m) { fixFromRos(topic, m); });
    if (!with_velocity_) return;
    const std::string vtopic = rosTopic("velocity_topic");
    subscribeTopic<geometry_msgs::msg::TwistWithCovarianceStamped>(
        vtopic, rosQos(), [this, vtopic](const geometry_msgs::msg::TwistWithCovarianceStamped& m) {
          velocityFromRos(vtopic, m);
        });
  }
  // ---- source mcap: a run.mcap's GnssFix read as its gnss.csv, or NavSatFix (+ velocity) as
  // from ROS 2 ----
  void configureMcap() {
    const auto& p = params();
    vel_tolerance_ns_ = std::llround(p.getDouble("velocity_tolerance_s") * 1e9);
    with_velocity_ = !p.getString("velocity_topic").empty();
    // A NavSatFix's altitude is ellipsoidal and its velocity ENU by definition, a GnssFix's as
    // the project defines them: the table's datum and conventions do not apply.
    rows_.alt_offset_m = 0;
    rows_.velocity_up = false;
    rows_.rtklib_quality = false;
    auto src = openMcap(mcapWants(p));
    if (src->typeOf(0) == runtime::WireTraits<msg::GnssFix>::name) {
      if (with_velocity_)
        throw estimation::ConfigError(name() + ".parameters.velocity_topic",
                                      p.getString("topic") +
                                          " is fusion/msg/GnssFix, which has its velocity: "
                                          "leave velocity_topic empty",
                                      p.getString("velocity_topic"));
      table_ = mcapRows(std::move(src), fields(), nativeColumns());
    } else {
      mcap_ = std::move(src);
    }
  }
  // The next fix of the NavSatFix (and velocity) messages, paired as from ROS 2; false at the end.
  bool produceMcap(int64_t* available_ns) {
    using Twist = geometry_msgs::msg::TwistWithCovarianceStamped;
    for (;;) {
      while (ready_.empty()) {
        McapTopics::Message m;
        if (!mcap_->next(&m)) {
          if (pending_) publishRosFix();  // the last fix: its velocity never came
          if (ready_.empty()) return false;
          break;
        }
        const std::string where = mcap_->where(m);
        if (!m.sample) {
          reject("undecodable", where + ": does not decode as " + *m.type);
          continue;
        }
        if (m.want == 0)
          fixFromRos(where, *static_cast<const sensor_msgs::msg::NavSatFix*>(m.sample));
        else
          velocityFromRos(where, *static_cast<const Twist*>(m.sample));
      }
      prepared_ = ready_.front();
      ready_.pop_front();
      if (droppedByOutage(prepared_.t_ns)) continue;
      *available_ns = prepared_.t_ns;
      return true;
    }
  }

  // A 3x3 block of a ROS covariance (row-major, ENU) in NED, or `fallback` (diagonal of
  // standard deviations) when it is unknown or not provided; false when malformed.
  bool rosCovariance(const std::array<double, 9>& c, bool diagonal_only,
                     const Eigen::Vector3d& fallback, Eigen::Matrix3d* P) {
    const auto k = ros2::covarianceKind(c);
    if (k == ros2::CovarianceKind::kMalformed) return false;
    if (k != ros2::CovarianceKind::kProvided) {
      *P = fallback.cwiseAbs2().asDiagonal();
      return true;
    }
    std::array<double, 9> d = c;
    if (diagonal_only)
      for (int i = 0; i < 9; ++i)
        if (i % 4 != 0) d[static_cast<std::size_t>(i)] = 0;
    *P = ros2::covarianceFromRos(d, nav::ros::enuFromNed());
    return true;
  }
  void fixFromRos(const std::string& topic, const sensor_msgs::msg::NavSatFix& m) {
    int64_t t = 0;
    if (!rosSampleTime(m.header(), topic, &t)) return;
    if (m.status().status() < 0) {
      reject("no_fix", topic + ": status NO_FIX");
      return;
    }
    if (!std::isfinite(m.latitude()) || !std::isfinite(m.longitude()) ||
        !std::isfinite(m.altitude()) || std::abs(m.latitude()) > 90 ||
        std::abs(m.longitude()) > 180) {
      reject("non_finite", topic + ": latitude, longitude or altitude not finite or out of range");
      return;
    }
    Fix f;
    // position_covariance_type: 0 unknown, 1 approximated, 2 diagonal known, 3 known.
    if (!rosCovariance(m.position_covariance(), m.position_covariance_type() == 2, rows_.pos_std_m,
                       &f.pos_cov)) {
      reject("bad_covariance", topic +
                                   ": position_covariance with a non-finite element or a "
                                   "negative variance");
      return;
    }
    if (m.position_covariance_type() == 0) f.pos_cov = rows_.pos_std_m.cwiseAbs2().asDiagonal();
    f.t_ns = t;
    f.lat_deg = m.latitude();
    f.lon_deg = m.longitude();
    f.alt_m = m.altitude() + rows_.alt_offset_m;
    f.vel_ned_mps = Eigen::Vector3d::Constant(NAN);
    f.vel_cov = rows_.vel_std_mps.cwiseAbs2().asDiagonal();
    f.fix_type = m.status().status() == 2 ? 2 : 1;  // GBAS (RTK, float or fixed) or single/SBAS
    f.num_sats = 0;                                 // NavSatFix does not say
    rosAccepted(t);
    if (pending_) publishRosFix();  // its velocity never came
    fix_ = f;
    pending_ = true;
    if (!with_velocity_ || (have_vel_ && std::abs(vel_t_ - t) <= vel_tolerance_ns_)) {
      if (with_velocity_) attachVelocity();
      publishRosFix();
    }
  }
  void velocityFromRos(const std::string& topic,
                       const geometry_msgs::msg::TwistWithCovarianceStamped& m) {
    std::string why;
    const std::string reason = ros2::checkHeader(m.header(), "", &why);
    if (!reason.empty()) {
      reject("velocity_" + reason, topic + ": " + why);
      return;
    }
    if (!ros2::finite(m.twist().twist().linear())) {
      reject("velocity_non_finite", topic + ": linear velocity not finite");
      return;
    }
    std::array<double, 9> c{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        c[static_cast<std::size_t>(3 * i + j)] =
            m.twist().covariance()[static_cast<std::size_t>(6 * i + j)];
    Eigen::Matrix3d P;
    if (!rosCovariance(c, false, rows_.vel_std_mps, &P)) {
      reject("velocity_bad_covariance", topic +
                                            ": covariance with a non-finite element or a "
                                            "negative variance");
      return;
    }
    vel_t_ = rosTimeNs(m.header().stamp());
    vel_ned_ = nav::ros::enuFromNed() * vec(m.twist().twist().linear());
    vel_cov_ = P;
    have_vel_ = true;
    if (!pending_) return;
    if (std::abs(vel_t_ - fix_.t_ns) <= vel_tolerance_ns_) {
      attachVelocity();
      publishRosFix();
    } else if (vel_t_ > fix_.t_ns) {
      publishRosFix();  // a later velocity: this fix's never came
    }
  }
  void attachVelocity() {
    fix_.vel_ned_mps = vel_ned_;
    fix_.vel_cov = vel_cov_;
  }
  // The paired fix: published at once from ROS 2, queued for produceMcap from a file.
  void publishRosFix() {
    pending_ = false;
    if (mcap_) {
      ready_.push_back(fix_);
      return;
    }
    fillFix(msg_, fix_);
    out_.publish(msg_);
  }

  // The sources whose epochs the driver solves (and publishes raw).
  bool raw_source() const {
    return source() == "rinex" || source() == "ubx" || source() == "rtcm3" || sky_.has_value();
  }
  void startRaw() {
    raw_ = advertise<msg::GnssRaw>("raw");
    raw_readers_expected_ = rawReadersExpected(launchConfig(), name());
    every(0.25, [this] { copySolverCounters(); });
  }
  void copySolverCounters() {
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

  void configureRinex() {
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
      throw estimation::ConfigError(name() + ".parameters.navigation_file",
                                    "holds no GPS ephemeris", nav_path);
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

  // ---- sources ubx, rtcm3, nmea: a receiver's stream (core/gnss receiver_stream.hpp) from a
  // file, a serial device or a TCP server (components/common byte_source.hpp) ----
  bool receiver_source() const {
    return source() == "ubx" || source() == "rtcm3" || source() == "nmea";
  }
  gnss::ReceiverProtocol protocol() const {
    return source() == "ubx"     ? gnss::ReceiverProtocol::kUbx
           : source() == "rtcm3" ? gnss::ReceiverProtocol::kRtcm3
                                 : gnss::ReceiverProtocol::kNmea;
  }
  void configureReceiver() {
    const auto& p = params();
    const std::string file = p.getString("file"), device = p.getString("device"),
                      tcp = p.getString("tcp");
    reference_week_ = referenceWeek(p.getString("approximate_date"));
    stream_.emplace(protocol(), reference_week_);
    auto log_source = [this](bool warning, const std::string& text) {
      if (warning)
        log().warn(text);
      else
        log().info(text);
    };
    try {
      if (!device.empty())
        bytes_ = openSerialSource(device, static_cast<int>(p.getInt("baud")), log_source);
      else if (!tcp.empty())
        bytes_ = openTcpSource(tcp, log_source);
      else
        bytes_ = openFileSource(file);
    } catch (const std::exception& e) {
      throw estimation::ConfigError(name() + ".parameters." +
                                        (!device.empty() ? "device"
                                         : !tcp.empty()  ? "tcp"
                                                         : "file"),
                                    e.what(),
                                    !device.empty() ? device
                                    : !tcp.empty()  ? tcp
                                                    : file);
    }
    live_device_ = bytes_->live();
    time_offset_ns_ = std::llround(p.getDouble("time_offset_s") * 1e9);
    if (source() == "nmea") {
      // The receiver's own fixes, on UTC; GPST needs the leap seconds said.
      leap_ = p.getString("time_base") == "gpst" ? static_cast<int>(p.getInt("leap_seconds")) : 0;
      if (p.getString("time_base") == "gpst" && leap_ < 0)
        throw estimation::ConfigError(name() + ".parameters.leap_seconds",
                                      "NMEA times are UTC: time_base gpst needs leap_seconds "
                                      "(18 since 2017)",
                                      std::to_string(leap_));
      return;
    }
    gnss::RinexNav nav;
    if (!p.getString("navigation_file").empty()) {
      try {
        nav = gnss::readRinexNav(p.getString("navigation_file"));
      } catch (const gnss::RinexError& e) {
        throw estimation::ConfigError(name() + ".parameters.navigation_file", e.what(),
                                      p.getString("navigation_file"));
      }
    }
    // The stream brings what a navigation file would: ephemerides, Klobuchar, leap seconds.
    gnss::RinexNav checked = nav;
    checked.klobuchar.valid = true;
    if (!checked.leap_seconds) checked.leap_seconds = 0;
    const RinexSettings r = rinexSettings(p, checked, name());
    gnss::SppConfig spp = r.spp;
    want_klobuchar_ = spp.ionosphere == gnss::IonosphereModel::kKlobuchar;
    leap_from_stream_ =
        p.getString("time_base") != "gpst" && p.getInt("leap_seconds") < 0 && !nav.leap_seconds;
    leap_ = leap_from_stream_ ? -1 : r.leap_seconds;
    if (leap_from_stream_ && source() == "rtcm3") {  // RTCM 3 does not say them
      leap_ = kLeapSecondsSince2017;
      leap_from_stream_ = false;
      log().info("leap seconds: ", leap_,
                 " (RTCM 3 does not carry them; set leap_seconds for "
                 "data before 2017)");
    }
    if (p.getString("ephemerides") == "file") {
      if (bytes_->live())
        throw estimation::ConfigError(name() + ".parameters.ephemerides",
                                      "file needs a file: a live stream has no later ephemerides",
                                      "file");
      // Post-processing: every ephemeris (and the Klobuchar coefficients) of the file first.
      gnss::ReceiverStream scan(protocol(), reference_week_);
      std::vector<gnss::ReceiverEvent> ev;
      auto f = openFileSource(file);
      uint8_t buf[65536];
      for (long n; (n = f->read(buf, sizeof buf, 0)) > 0;)
        scan.feed(buf, static_cast<std::size_t>(n), &ev);
      scan.finish(&ev);
      for (const auto& e : ev) {
        if (e.kind == gnss::ReceiverEvent::Kind::kEphemeris) nav.gps.push_back(e.ephemeris);
        if (e.kind == gnss::ReceiverEvent::Kind::kKlobuchar && !nav.klobuchar.valid)
          nav.klobuchar = e.klobuchar;
      }
      log().info("ephemerides: the file's ", nav.gps.size(), " (ephemerides: file)");
      from_file_ = true;
    }
    if (want_klobuchar_ && !nav.klobuchar.valid) {
      spp.ionosphere = gnss::IonosphereModel::kNone;
      log().info(
          "ionosphere: none until the stream's Klobuchar coefficients arrive (GPS "
          "subframe 4 page 18, sent every 12.5 min)");
    }
    rx_.configure(std::move(nav), spp, Eigen::Vector3d::Zero());
    startRaw();
  }
  static constexpr int kLeapSecondsSince2017 = 18;
  // approximate_date "YYYY/MM/DD" -> its GPS week, 0 for "".
  int referenceWeek(const std::string& date) const {
    if (date.empty()) return 0;
    int y = 0, m = 0, d = 0;
    if (std::sscanf(date.c_str(), "%d/%d/%d", &y, &m, &d) != 3 || m < 1 || m > 12 || d < 1 ||
        d > 31 || y < 1980)
      throw estimation::ConfigError(name() + ".parameters.approximate_date", "expected YYYY/MM/DD",
                                    date);
    return gnss::GpsTime::fromCalendar(y, m, d, 0, 0, 0).week;
  }

  bool produceReceiver(int64_t* available_ns) {
    for (;;) {
      while (next_event_ >= events_.size()) {
        events_.clear();
        next_event_ = 0;
        uint8_t buf[65536];
        const long n = bytes_->read(buf, sizeof buf, 200);
        if (n < 0) {
          stream_->finish(&events_);
          if (events_.empty()) return false;
          break;
        }
        if (n == 0) {
          if (stopRequested()) return false;
          continue;
        }
        stream_->feed(buf, static_cast<std::size_t>(n), &events_);
      }
      const gnss::ReceiverEvent& e = events_[next_event_++];
      switch (e.kind) {
        case gnss::ReceiverEvent::Kind::kEphemeris:
          ++ephemerides_;
          if (!from_file_) rx_.addEphemeris(e.ephemeris);
          continue;
        case gnss::ReceiverEvent::Kind::kKlobuchar:
          if (!from_file_ && want_klobuchar_) {
            rx_.setIonosphere(e.klobuchar, gnss::IonosphereModel::kKlobuchar);
            log().info("ionosphere: the broadcast Klobuchar coefficients from now on");
          }
          continue;
        case gnss::ReceiverEvent::Kind::kFix: {
          const int64_t t = e.fix.utc_ns + int64_t{leap_} * 1'000'000'000 + time_offset_ns_;
          if (droppedByOutage(t)) continue;
          fix_ = fixFromReceiver(e.fix, t, rows_);
          *available_ns = t;
          return true;
        }
        case gnss::ReceiverEvent::Kind::kEpoch: {
          if (leap_from_stream_ && e.leap_seconds >= 0 && e.leap_seconds != leap_) {
            log().info("leap seconds from the receiver: ", e.leap_seconds);
            leap_ = e.leap_seconds;
          }
          if (leap_ < 0) {
            ++counter("epochs_waiting_for_leap_seconds");
            continue;
          }
          const int64_t rx_ns = e.epoch.time.unixUtcNs(leap_) + time_offset_ns_;
          if (droppedByOutage(rx_ns)) continue;
          solveEpoch(e.epoch, rx_ns, bytes_->where());
          *available_ns = rx_ns;
          return true;
        }
      }
    }
  }

  void configureConstellation(const sim::GnssSimConfig& g) {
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

  // The injected outages: true when t_ns falls in one (the epoch is dropped); logs where each
  // starts and ends.
  bool droppedByOutage(int64_t t_ns) {
    bool changed = false;
    const bool out = outages_.at(t_ns, &changed) >= 0;
    if (changed)
      log().info(out ? "injected outage: fixes dropped from t = " : "outage over at t = ",
                 std::to_string(t_ns * 1e-9), " s");
    return out;
  }

  // One receiver epoch: the single-point solution (the fix, when valid) and the raw record.
  void solveEpoch(const gnss::ObsEpoch& e, int64_t rx_ns, const std::string& where) {
    bool changed = false;
    const int keep = limits_.at(rx_ns, &changed);
    if (changed)
      log().info(keep < 0
                     ? std::string("injected few satellites over: all of them again")
                     : "injected few satellites: only the " + std::to_string(keep) + " highest",
                 " from t = ", std::to_string(rx_ns * 1e-9), " s");
    const EpochTexts texts = rx_.solve(e, rx_ns, where, keep);
    if (!texts.info.empty()) log().info(texts.info);
    if (!texts.warn.empty()) log().warn(texts.warn);
    if (rx_.solution().valid) fix_ = fixFromSolution(rx_.solution(), rx_ns);
  }

  // A scenario with a constellation: the receiver's epochs along the true trajectory (its sample
  // times, latency and outages from the scenario), solved like a RINEX epoch.
  bool produceConstellation(int64_t* available_ns) {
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
    const int64_t rx_ns =
        s.t_ns + std::llround(sky_->clockBias_m() / gnss::kSpeedOfLight_mps * 1e9);
    solveEpoch(e, rx_ns, "scenario t = " + std::to_string(t_s) + " s");
    *available_ns = s.available_ns + (rx_ns - s.t_ns);
    return true;
  }

  bool produce(int64_t* available_ns) override {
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
  void publishPrepared() override {
    if (raw_source()) raw_.publish(rx_.raw());
    if (!raw_source() || rx_.solution().valid) {
      fillFix(msg_, mcap_ ? prepared_ : fix_);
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
  // Source ros2: a fix waiting for its velocity, and the newest velocity.
  bool with_velocity_ = false, pending_ = false, have_vel_ = false;
  int64_t vel_tolerance_ns_ = 0, vel_t_ = 0;
  Eigen::Vector3d vel_ned_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d vel_cov_ = Eigen::Matrix3d::Identity();
  RowOptions rows_;
  std::string last_fault_;
  EpochWindows outages_, limits_;  // outages_s, few_satellites_s
  std::optional<sim::GnssSim> sim_;
  std::unique_ptr<sensorlog::RowSource> table_;
  // source mcap with NavSatFix: the file, the fixes paired and waiting, the one prepared
  std::unique_ptr<McapTopics> mcap_;
  std::deque<Fix> ready_;
  Fix prepared_;
  std::vector<double> row_;
  // source sim with a constellation
  std::optional<gnss::ConstellationSim> sky_;
  sim::GnssSimConfig sc_gnss_;
  sim::TrajectoryConfig sim_trajectory_;
  int last_limit_ = -1;
  // source rinex (and a constellation: its raw records and solutions)
  int raw_readers_expected_ = 0;
  runtime::Publisher<msg::GnssRaw> raw_;
  gnss::RinexObs obs_;
  SppReceiver rx_;
  std::size_t next_epoch_ = 0;
  int leap_ = 0;
  int64_t time_offset_ns_ = 0;
  bool no_fix_reported_ = false;
  // sources ubx, rtcm3, nmea
  std::unique_ptr<ByteSource> bytes_;
  std::optional<gnss::ReceiverStream> stream_;
  std::vector<gnss::ReceiverEvent> events_;
  std::size_t next_event_ = 0;
  int reference_week_ = 0;
  uint64_t ephemerides_ = 0;
  bool want_klobuchar_ = false, leap_from_stream_ = false, from_file_ = false;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::GnssDriver;
FUSION_REGISTER_COMPONENT("gnss", GnssDriver)
