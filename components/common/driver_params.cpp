// The drivers' shared parameters (DRIVERS.md): the schema every driver has, its launch-time
// rule, the heartbeat topics a rejoining driver reads, units, the replay table's mapping and the
// triad calibration block.
// driver.cpp is the streaming itself.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "driver.hpp"
#include "fusion/estimation/status.hpp"
#include "fusion/nav/rotation.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/scenario/scenario.hpp"

namespace fusion::components {

namespace {
constexpr double kPi = 3.14159265358979323846;
const std::map<std::string, std::map<std::string, double>>& unitTable() {
  static const std::map<std::string, std::map<std::string, double>> t = {
      {"gyro", {{"rad/s", 1.0}, {"deg/s", kPi / 180}, {"mrad/s", 1e-3}}},
      {"accel", {{"m/s2", 1.0}, {"g", 9.80665}, {"mg", 9.80665e-3}}},
      {"mag", {{"uT", 1.0}, {"nT", 1e-3}, {"T", 1e6}, {"gauss", 100.0}, {"mG", 0.1}}},
      {"angle", {{"deg", 1.0}, {"rad", 180 / kPi}}},  // positions are kept in degrees
      {"length", {{"m", 1.0}, {"km", 1e3}, {"ft", 0.3048}}},
      {"speed", {{"m/s", 1.0}, {"km/h", 1 / 3.6}, {"knot", 0.514444}}},
      {"temperature", {{"C", 1.0}}},
      {"level", {{"dl", 1.0}}},
  };
  return t;
}
}  // namespace

double unitFactor(const std::string& quantity, const std::string& unit) {
  const auto q = unitTable().find(quantity);
  if (q == unitTable().end()) throw estimation::ConfigError("units", "unknown quantity", quantity);
  const auto u = q->second.find(unit);
  if (u == q->second.end()) {
    std::string known;
    for (const auto& [k, v] : q->second)
      known += (known.empty() ? "" : ", ") + k;
    throw estimation::ConfigError("units." + quantity, "must be one of: " + known, unit);
  }
  return u->second;
}

std::vector<std::pair<std::string, std::string>> checkSource(const runtime::LaunchConfig& cfg,
                                                             const std::string& instance) {
  const auto& p = cfg.components.at(instance).params;
  const std::string& source = p.getString("source");
  if (source == "sim" && p.getString("scenario").empty())
    return {{"parameters.scenario", "required with source sim"}};
  // A receiver's stream (gnss ubx, rtcm3, nmea) comes from a file, a device or a TCP server.
  const auto& all = p.all();
  auto set = [&](const char* k) {
    const auto it = all.find(k);
    const auto* v = it == all.end() ? nullptr : std::get_if<std::string>(&it->second);
    return v && !v->empty();
  };
  const bool receiver = source == "ubx" || source == "rtcm3" || source == "nmea";
  if (receiver) {
    const int n = set("file") + set("device") + set("tcp");
    if (n != 1)
      return {{"parameters.file", "source " + source +
                                      " reads exactly one of file, device (a "
                                      "serial port) and tcp (host:port); " +
                                      std::to_string(n) + " are set"}};
    return {};
  }
  if (source != "sim" && source != "ros2" && p.getString("file").empty())
    return {{"parameters.file", "required with source " + source}};
  if (source == "mcap" && std::filesystem::is_directory(p.getString("file")))
    return {{"parameters.file",
             "source mcap reads an MCAP file (a ROS 2 bag's .mcap, a run's "
             "run.mcap), not a folder"}};
  return {};
}

std::vector<std::pair<std::string, std::string>> checkMcap(
    const runtime::LaunchConfig& cfg, const std::string& instance,
    const std::vector<McapTopics::Want>& wants) {
  const auto& p = cfg.components.at(instance).params;
  if (p.getString("source") != "mcap" || p.getString("file").empty()) return {};
  try {
    McapTopics t(p.getString("file"), wants, "parameters", [](const std::string&) {});
  } catch (const estimation::ConfigError& e) {
    return {{e.parameter(), e.rule()}};
  } catch (const std::exception& e) {
    return {{"parameters.file", e.what()}};
  }
  return {};
}

std::string rosTopicOf(const runtime::LaunchConfig& cfg, const std::string& instance,
                       const std::string& param) {
  return runtime::resolveRos2Topic(cfg.components.at(instance).params.getString(param), cfg.vehicle,
                                   instance);
}

std::vector<std::string> driverSubscriptions(const runtime::LaunchConfig& cfg,
                                             const std::string& instance) {
  std::vector<std::string> topics = vehicleTimeTopics(cfg, instance);
  const auto& p = cfg.components.at(instance).params;
  if (p.getString("source") != "ros2") return topics;
  topics.push_back(rosTopicOf(cfg, instance, "topic"));
  if (p.all().count("velocity_topic") && !p.getString("velocity_topic").empty())
    topics.push_back(rosTopicOf(cfg, instance, "velocity_topic"));
  return topics;
}

std::vector<ParamSpec> commonParams(const std::string& stream,
                                    const std::vector<std::string>& sources,
                                    const std::vector<std::string>& fields) {
  std::vector<std::string> keys = fields;
  keys.insert(keys.begin(), "time");
  std::vector<std::string> quantities;
  for (const auto& [k, v] : unitTable())
    quantities.push_back(k);
  return {
      ParamSpec::String("source", sources[0]).oneOf(sources).doc("where samples come from"),
      ParamSpec::String("scenario", "")
          .validatedBy([](const std::string& p) -> std::string {
            if (!std::filesystem::is_regular_file(p))
              return "must be a scenario file, not a folder";
            try {
              scenario::loadScenarioFile(p);
              return "";
            } catch (const runtime::LaunchError& e) {
              std::string all = "the scenario file is refused:";
              for (const auto& i : e.issues())
                all += " " + i.str() + ";";
              return all;
            } catch (const std::exception& e) {
              return std::string("the scenario file is refused: ") + e.what();
            }
          })
          .doc("scenario YAML file (source sim)"),
      ParamSpec::String("calibration_file", "")
          .mergesParameters()
          .doc("a file of this driver's calibration parameters (`fusion calibrate`, `fusion "
               "allan`): each key as if set here; a key set in both places is an error"),
      ParamSpec::String("file", "")
          .validatedBy([stream](const std::string& p) -> std::string {
            if (!std::filesystem::is_directory(p)) return "";
            // A sensor-log folder: it must hold this stream's file (raw_imu.csv for source raw).
            for (const std::string& f : {stream + ".csv", "raw_" + stream + ".csv"})
              if (std::filesystem::exists(std::filesystem::path(p) / f)) return "";
            return "a sensor-log folder without " + stream + ".csv";
          })
          .doc("sensor-log folder (uses " + stream +
               ".csv) or any delimited file with `columns` (source replay or raw); an MCAP "
               "file (source mcap)"),
      ParamSpec::String("format", "csv")
          .oneOf({"csv", "whitespace"})
          .doc("field separator of `file`: csv (one `delimiter` character) or runs of spaces "
               "and tabs"),
      ParamSpec::String("delimiter", ",")
          .oneOf({",", ";", "tab", "|"})
          .doc("the field separator of a csv `file` (\";\": many European spreadsheets; tab)"),
      ParamSpec::Bool("header", true).doc("the file's first line names its columns"),
      ParamSpec::String("comment", "")
          .doc("lines starting with this are skipped (\"%\" for RTKLIB)"),
      ParamSpec::Map("columns").oneOf(keys).doc(
          "field -> column name or #index (\"#0 #1\" joins fields for a datetime time); "
          "default: the sensor-log names"),
      ParamSpec::Map("units")
          .oneOf(quantities)
          .doc("quantity -> unit of the file (gyro deg/s, accel g, mag gauss, ...); default SI"),
      ParamSpec::String("time_unit", "ns")
          .oneOf({"ns", "us", "ms", "s", "datetime"})
          .doc("unit of the time column"),
      ParamSpec::Double("time_scale", 1.0)
          .range(0.5, 2.0)
          .doc("clock scale applied to the file's time (drift)"),
      ParamSpec::Double("time_offset_s", 0.0)
          .withUnit("s")
          .doc("added to the file's time (replay, raw) or to a ROS 2 message's stamp (ros2)"),
      ParamSpec::Double("stamp_offset_s", 0.0)
          .withUnit("s")
          .doc("source mcap: added to every message's stamp (a clock offset, a latency measured "
               "by `fusion timing`); an MCAP message carries its own time, so time_scale and "
               "time_offset_s, which map a table's time column, do not apply to it"),
      ParamSpec::Double("speed", 1.0)
          .range(0, 1e6)
          .doc("replay speed: 1 = real time, N = N x, 0 = as fast as the pipeline takes it, "
               "lossless"),
      ParamSpec::Int("wait_for_subscribers", 1)
          .range(0, 1000)
          .doc("readers to wait for before streaming (volatile topics lose earlier samples)"),
      ParamSpec::Double("match_timeout_s", 10.0)
          .range(0, 3600)
          .withUnit("s")
          .doc("stream anyway after this wait"),
      ParamSpec::Double("max_time_jump_s", 3600)
          .range(1e-3, 1e9)
          .withUnit("s")
          .doc("replay: a row stamped more than this after the previous accepted row is "
               "rejected (time_jump): one corrupt stamp a year ahead must not make every later "
               "row go backwards"),
      ParamSpec::Double("rejoin_listen_s", 3.0)
          .range(0.1, 600)
          .withUnit("s")
          .doc("rejoining a running vehicle (a respawn, or --node N --rejoin) with speed > 0: "
               "how long to listen to the heartbeats of the other nodes' components for the data "
               "time they are at; the stream resumes there instead of at its start"),
      ParamSpec::Double("progress_period_s", 5.0)
          .range(0, 3600)
          .withUnit("s")
          .doc("progress line period, 0 = off"),
      ParamSpec::String("topic", stream == "imu"   ? "/imu/data"
                                 : stream == "mag" ? "/imu/mag"
                                                   : "/fix")
          .doc("source ros2: the ROS 2 topic of the driver's samples (a ROS name: /a/b is DDS "
               "rt/a/b; a relative name is in the vehicle's namespace); source mcap: the topic "
               "in the file (as ros2 bag names it: /imu/data; a run.mcap's /<vehicle>/imu)"),
      ParamSpec::String("frame_id", "")
          .doc("source ros2: the header.frame_id samples must have (others are rejected, "
               "rejected_frame_id); empty accepts any"),
      ParamSpec::String("reliability", "best_effort")
          .oneOf({"best_effort", "reliable"})
          .doc("source ros2: the reader's reliability. best_effort matches every ROS 2 writer "
               "(default and sensor-data profiles); reliable matches only reliable ones and "
               "then loses nothing on the way"),
      ParamSpec::DoubleList("mounting_rpy_deg", {0, 0, 0})
          .size(3)
          .withUnit("deg")
          .doc("sensor orientation with respect to the body (roll, pitch, yaw): v_b = R_bs v_s"),
  };
}

// The heartbeats of the components of the other nodes: each reports the newest sample time it
// published (`data_time_ns`), and they are transient local, so a driver restarting in a running
// vehicle hears the last one of every live component at once, even while the vehicle waits
// for its data.
std::vector<std::string> vehicleTimeTopics(const runtime::LaunchConfig& cfg,
                                           const std::string& instance) {
  std::set<std::string> own;
  for (const auto& n : cfg.nodes)
    if (std::find(n.components.begin(), n.components.end(), instance) != n.components.end())
      own.insert(n.components.begin(), n.components.end());
  std::vector<std::string> topics;
  for (const auto& [inst, cc] : cfg.components)
    if (!own.count(inst) && cc.heartbeat_period_s > 0) topics.push_back(cc.heartbeat_topic);
  return topics;
}

std::vector<ParamSpec> TriadCalibrationBlock::params(const std::string& p, const std::string& u,
                                                     const std::string& what) {
  return {
      ParamSpec::DoubleList(p + "_bias_" + u, {0, 0, 0})
          .size(3)
          .withUnit(u)
          .doc(what + " bias beta (sensor frame)"),
      ParamSpec::DoubleList(p + "_scale_factor_error_ppm", {0, 0, 0})
          .size(3)
          .withUnit("ppm")
          .doc(what + " scale-factor errors lambda"),
      ParamSpec::DoubleList(p + "_misalignment_mrad", {0, 0, 0, 0, 0, 0})
          .size(6)
          .withUnit("mrad")
          .doc(what + " misalignments d_xy d_xz d_yx d_yz d_zx d_zy"),
      ParamSpec::DoubleList(p + "_temperature_coefficient_" + u + "_per_c", {0, 0, 0})
          .size(3)
          .doc(what + " offset temperature coefficient a_T"),
      ParamSpec::Double(p + "_reference_temperature_c", 25.0)
          .range(-100, 200)
          .withUnit("degC")
          .doc("T_ref of a_T"),
  };
}

void TriadCalibrationBlock::configure(const runtime::Params& prm, const std::string& p,
                                      const std::string& u, double to_si) {
  sensors::TriadErrors e;
  const auto& b = prm.getDoubleList(p + "_bias_" + u);
  const auto& sf = prm.getDoubleList(p + "_scale_factor_error_ppm");
  const auto& mis = prm.getDoubleList(p + "_misalignment_mrad");
  const auto& tc = prm.getDoubleList(p + "_temperature_coefficient_" + u + "_per_c");
  e.bias = Eigen::Vector3d(b[0], b[1], b[2]) * to_si;
  e.scale_factor_error = Eigen::Vector3d(sf[0], sf[1], sf[2]) * 1e-6;
  e.d_xy = mis[0] * 1e-3;
  e.d_xz = mis[1] * 1e-3;
  e.d_yx = mis[2] * 1e-3;
  e.d_yz = mis[3] * 1e-3;
  e.d_zx = mis[4] * 1e-3;
  e.d_zy = mis[5] * 1e-3;
  cal.configure(e);
  temp_coeff = Eigen::Vector3d(tc[0], tc[1], tc[2]) * to_si;
  ref_c = prm.getDouble(p + "_reference_temperature_c");
}

Eigen::Vector3d TriadCalibrationBlock::apply(const Eigen::Vector3d& raw,
                                             double temperature_c) const {
  Eigen::Vector3d v = cal.calibrate(raw);
  if (std::isfinite(temperature_c)) v -= temp_coeff * (temperature_c - ref_c);
  return v;
}

// A replay table: a sensor-log folder (native columns, SI) or any delimited file through the
// `columns`, `units` and time parameters.
std::unique_ptr<sensorlog::TableReader> StreamDriver::openTable(
    const std::string& file_in_folder, const std::vector<std::string>& fields,
    const std::map<std::string, std::string>& native_columns,
    const std::map<std::string, double>& si_factor, const std::vector<std::string>& optional) {
  const auto& p = params();
  std::string path = p.getString("file");
  sensorlog::TableFormat format;
  sensorlog::TimeMap time;
  std::vector<sensorlog::FieldMap> maps;
  auto isOptional = [&](const std::string& f) {
    return std::find(optional.begin(), optional.end(), f) != optional.end();
  };
  if (std::filesystem::is_directory(path)) {  // a sensor-log folder: native names, SI, t_ns
    path = (std::filesystem::path(path) / file_in_folder).string();
    for (const auto& f : fields)
      maps.push_back({f, native_columns.at(f), 1.0, 0.0, isOptional(f)});
  } else {
    format.whitespace = p.getString("format") == "whitespace";
    const std::string d = p.getString("delimiter");
    format.delimiter = d == "tab" ? '\t' : d[0];
    format.header = p.getBool("header");
    format.comment = p.getString("comment");
    const auto& cols = p.getMap("columns");
    time.column = cols.count("time") ? cols.at("time") : "t_ns";
    time.unit = p.getString("time_unit");
    time.scale = p.getDouble("time_scale");
    time.offset_s = p.getDouble("time_offset_s");
    std::string missing;
    for (const auto& f : fields) {
      std::string col = cols.count(f) ? cols.at(f) : (format.header ? native_columns.at(f) : "");
      if (col.empty() && !isOptional(f)) missing += (missing.empty() ? "" : ", ") + f;
      maps.push_back({f, col, si_factor.at(f), 0.0, isOptional(f)});
    }
    if (!missing.empty())
      throw estimation::ConfigError(name() + ".parameters.columns",
                                    "a headerless file needs a column for every field", missing);
  }
  return std::make_unique<sensorlog::TableReader>(path, format, time, maps);
}

}  // namespace fusion::components
