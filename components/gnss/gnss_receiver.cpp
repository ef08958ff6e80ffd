// The gnss driver's sources ubx, rtcm3 and nmea: a receiver's stream (core/gnss
// receiver_stream.hpp) from a file, a serial device or a TCP server (components/common
// byte_source.hpp), solved epoch by epoch like RINEX.
#include "gnss_driver_class.hpp"

namespace fusion::components::gnss_driver {

bool GnssDriver::receiver_source() const {
  return source() == "ubx" || source() == "rtcm3" || source() == "nmea";
}

gnss::ReceiverProtocol GnssDriver::protocol() const {
  return source() == "ubx"     ? gnss::ReceiverProtocol::kUbx
         : source() == "rtcm3" ? gnss::ReceiverProtocol::kRtcm3
                               : gnss::ReceiverProtocol::kNmea;
}

void GnssDriver::configureReceiver() {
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

int GnssDriver::referenceWeek(const std::string& date) const {
  if (date.empty()) return 0;
  int y = 0, m = 0, d = 0;
  if (std::sscanf(date.c_str(), "%d/%d/%d", &y, &m, &d) != 3 || m < 1 || m > 12 || d < 1 ||
      d > 31 || y < 1980)
    throw estimation::ConfigError(name() + ".parameters.approximate_date", "expected YYYY/MM/DD",
                                  date);
  return gnss::GpsTime::fromCalendar(y, m, d, 0, 0, 0).week;
}

bool GnssDriver::produceReceiver(int64_t* available_ns) {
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

}  // namespace fusion::components::gnss_driver
