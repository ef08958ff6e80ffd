// The gnss driver's description: its parameters (the common driver ones and its own), topics and
// launch-time checks, and which components read its raw topic. gnss.cpp is the component.
#include <algorithm>
#include <filesystem>

#include "../common/driver.hpp"
#include "gnss_driver.hpp"

namespace fusion::components::gnss_driver {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::QosRole;

const std::vector<std::string>& fields() {
  static const std::vector<std::string> f = {"lat",    "lon",    "alt",      "vel_n",   "vel_e",
                                             "vel_d",  "std_n",  "std_e",    "std_d",   "std_vn",
                                             "std_ve", "std_vd", "fix_type", "num_sats"};
  return f;
}

std::vector<McapTopics::Want> mcapWants(const runtime::Params& p) {
  using runtime::WireTraits;
  std::vector<McapTopics::Want> wants = {
      {p.getString("topic"),
       {WireTraits<msg::GnssFix>::name, WireTraits<sensor_msgs::msg::NavSatFix>::name},
       "topic"}};
  if (!p.getString("velocity_topic").empty())
    wants.push_back({p.getString("velocity_topic"),
                     {WireTraits<geometry_msgs::msg::TwistWithCovarianceStamped>::name},
                     "velocity_topic"});
  return wants;
}

ComponentSpec describe() {
  ComponentSpec s;
  s.summary =
      "GNSS driver: simulated, replayed, RINEX, ROS 2 or MCAP fixes -> GnssFix with covariance";
  s.params = commonParams(
      "gnss", {"sim", "replay", "rinex", "ubx", "rtcm3", "nmea", "ros2", "mcap"}, fields());
  s.subscribes_by_name = driverSubscriptions;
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
    if (problems.empty()) problems = checkMcap(cfg, instance, mcapWants(p));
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
      ParamSpec::String("velocity_topic", "")
          .doc("source ros2 or mcap (with a NavSatFix topic): a "
               "geometry_msgs/TwistWithCovarianceStamped topic of the receiver's velocity (ENU; "
               "the u-blox driver's /fix_velocity), paired with the fix of the same stamp; empty: "
               "fixes without velocity"),
      ParamSpec::Double("velocity_tolerance_s", 0.005)
          .range(0, 10)
          .withUnit("s")
          .doc("source ros2 or mcap: a velocity belongs to a fix when their stamps differ by at "
               "most this; a fix waits for its velocity until a later velocity or fix arrives"),
      ParamSpec::DoubleList("outages_s", {})
          .range(0, 1e9)
          .doc("replay, rinex, ubx, rtcm3, nmea, mcap: injected outages as start, duration pairs "
               "in s after the first epoch (every fix and raw epoch inside one is dropped)"),
      ParamSpec::DoubleList("few_satellites_s", {})
          .range(0, 1e9)
          .doc("rinex, ubx, rtcm3: injected windows of few satellites as start, duration, count "
               "triples (s after the first epoch, a whole count): each epoch inside one is solved "
               "and published raw with only its `count` highest satellites (of those the full "
               "solution used); with fewer than 4 there is no fix, the raw epoch still goes to a "
               "tightly coupled filter"),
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
               "ephemerides; ubx: optional, ephemerides beside those the stream brings"),
      ParamSpec::String("device", "")
          .doc("ubx, rtcm3, nmea: a serial device to read live instead of `file` (a receiver on "
               "USB or a UART, raw 8N1; reopened every second when it goes away)"),
      ParamSpec::Int("baud", 115200)
          .range(4800, 921600)
          .doc("ubx, rtcm3, nmea: the serial device's baud rate (4800 .. 921600)"),
      ParamSpec::String("tcp", "").doc(
          "ubx, rtcm3, nmea: host:port of a TCP server to read live instead of `file` (a "
          "receiver's port, RTKLIB str2str; reconnected every second when it goes away)"),
      ParamSpec::String("approximate_date", "")
          .doc("rtcm3: YYYY/MM/DD near the data, for the GPS week RTCM 3 leaves out (its MSMs "
               "carry the time of week only); \"\" = the week of the first 1019 ephemeris, "
               "else the era 2019-2038"),
      ParamSpec::String("ephemerides", "received")
          .oneOf({"received", "file"})
          .doc("ubx, rtcm3: each epoch solved with the ephemerides received before it, as the "
               "receiver had them (received), or with every one the file holds, as a RINEX "
               "navigation file made from it gives them (file: post-processing, rnx2rtkp's "
               "view)"),
      ParamSpec::String("ionosphere", "klobuchar")
          .oneOf({"klobuchar", "dual_frequency", "none"})
          .doc("rinex, ubx, rtcm3: broadcast Klobuchar model on L1, or the ionosphere-free L1/L2 "
               "combination (needs both pseudoranges)"),
      ParamSpec::String("troposphere", "saastamoinen")
          .oneOf({"saastamoinen", "none"})
          .doc("rinex, ubx, rtcm3: troposphere model (Saastamoinen, standard atmosphere)"),
      ParamSpec::Double("elevation_mask_deg", 15.0)
          .range(0, 90)
          .withUnit("deg")
          .doc("rinex, ubx, rtcm3: satellites below are not used"),
      ParamSpec::Double("code_sigma_floor_m", 0.3)
          .range(1e-3, 100)
          .withUnit("m")
          .doc("rinex, ubx, rtcm3: pseudorange noise, sigma(el)^2 = floor^2 + elevation_term^2 / "
               "sin(el)"),
      ParamSpec::Double("code_sigma_elevation_m", 0.3)
          .range(0, 100)
          .withUnit("m")
          .doc("rinex, ubx, rtcm3: elevation term of the pseudorange noise"),
      ParamSpec::Double("range_rate_sigma_mps", 0.1)
          .range(1e-4, 100)
          .withUnit("m/s")
          .doc(
              "rinex, ubx, rtcm3: Doppler range-rate noise at zenith (scales with elevation as the "
              "pseudorange's)"),
      ParamSpec::Bool("raim", true)
          .doc("rinex, ubx, rtcm3: chi-square residual test with exclusion of one satellite"),
      ParamSpec::Double("raim_false_alarm_probability", 1e-3)
          .range(1e-9, 0.5)
          .doc("rinex, ubx, rtcm3: per-epoch false-alarm probability of the residual test"),
      ParamSpec::Double("max_gdop", 30.0)
          .range(1, 1e6)
          .doc("rinex, ubx, rtcm3: epochs with a larger GDOP give no fix"),
      ParamSpec::Int("leap_seconds", -1)
          .range(-1, 100)
          .withUnit("s")
          .doc("rinex, ubx: GPST - UTC for the stamps on the common (UTC) time base; -1 = the "
               "navigation file's LEAP SECONDS (ubx: the receiver's, RXM-RAWX leapS)"),
      ParamSpec::String("time_base", "utc")
          .oneOf({"utc", "gpst"})
          .doc("rinex, ubx, rtcm3: stamps in ns since 1970 on UTC (GPST minus the leap seconds) or "
               "on GPST"),
  };
  s.params.insert(s.params.end(), more.begin(), more.end());
  s.topics = {
      {"out", Direction::kPublish, runtime::WireTraits<msg::GnssFix>::name, "gnss",
       QosRole::kSensor, "GNSS fixes (antenna position, NED velocity)"},
      {"raw", Direction::kPublish, runtime::WireTraits<msg::GnssRaw>::name, "gnss_raw",
       QosRole::kSensor, "rinex: raw measurements per satellite with the satellites' states"}};
  return s;
}

int rawReadersExpected(const runtime::LaunchConfig& cfg, const std::string& self) {
  const auto* b = cfg.components.at(self).topic("raw");
  if (!b) return 0;
  int n = 0;
  for (const auto& [inst, cc] : cfg.components) {
    if (inst == self) continue;
    if (cc.type == "recorder") {
      const std::string rec = cc.params.getString("record");
      bool records = rec == "all";
      for (const auto& t : runtime::splitList(rec))
        records = records || runtime::resolveTopic(t, cfg.vehicle, inst) == b->topic;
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

}  // namespace fusion::components::gnss_driver
