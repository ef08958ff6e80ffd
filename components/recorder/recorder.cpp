// recorder: writes any set of the launch file's topics into a run folder in the sensor-log format
// (docs/formats/sensor-log.md), plus the effective launch configuration (launch.yaml), so every
// run can be replayed (`source: replay, file: <run folder>`) and analysed. A simulated run also
// gets its scenario (scenario_<instance>.yaml), faults.csv (the injected GNSS faults and outages)
// and truth.csv (the true trajectory and the IMU's true biases).
// Files by the topic's wire type (<name>: the topic below the vehicle, '/' -> '_'):
//   Imu, MagneticField, GnssFix -> <name>.csv (imu.csv, mag.csv, gnss.csv: replayable as they are)
//   SyncedSample -> <name>_imu.csv, <name>_mag.csv, <name>_gnss.csv and <name>_order.csv
//                   (t_ns, stream 0 imu / 1 mag / 2 gnss / 3 gnss_raw, interpolated 0/1): the
//                   merged order; <name>_gnss_raw.csv once a raw epoch passes
//   NavState -> nav_<publisher>.csv, Heading -> heading_<publisher>.csv,
//   FilterHealth -> health_<publisher>.csv
//   GnssRaw -> <name>.csv, one row per satellite of each epoch (t_ns repeats)
// Numbers are written in their shortest exact form, so the same samples give the same bytes.
#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <unistd.h>

#include "fusion/estimation/status.hpp"
#include "fusion/runlog/faults.hpp"
#include "fusion/runlog/health.hpp"
#include "fusion/runlog/nav.hpp"
#include "fusion/runlog/truth.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/scenario/scenario.hpp"
#include "fusion/sensorlog/csv.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;
using sensorlog::CsvWriter;

const std::vector<std::string> kImuCols = {"gyro_x_radps", "gyro_y_radps", "gyro_z_radps",
                                           "accel_x_mps2", "accel_y_mps2", "accel_z_mps2",
                                           "temperature_c"};
const std::vector<std::string> kMagCols = {"mag_x_uT", "mag_y_uT", "mag_z_uT"};
const std::vector<std::string> kGnssCols = {
    "lat_deg", "lon_deg", "alt_m",      "vel_n_mps",  "vel_e_mps",  "vel_d_mps", "std_n_m",
    "std_e_m", "std_d_m", "std_vn_mps", "std_ve_mps", "std_vd_mps", "fix_type",  "num_sats"};

std::vector<double> row(const msg::Imu& m) {
  return {m.angular_rate_radps().x(),
          m.angular_rate_radps().y(),
          m.angular_rate_radps().z(),
          m.specific_force_mps2().x(),
          m.specific_force_mps2().y(),
          m.specific_force_mps2().z(),
          m.temperature_c()};
}
std::vector<double> row(const msg::MagneticField& m) {
  return {m.field_uT().x(), m.field_uT().y(), m.field_uT().z()};
}
std::vector<double> row(const msg::GnssFix& m) {
  const auto& p = m.position_covariance_ned();
  const auto& v = m.velocity_covariance_ned();
  return {m.lat_deg(),
          m.lon_deg(),
          m.alt_m(),
          m.velocity_ned_mps().x(),
          m.velocity_ned_mps().y(),
          m.velocity_ned_mps().z(),
          std::sqrt(p[0]),
          std::sqrt(p[4]),
          std::sqrt(p[8]),
          std::sqrt(v[0]),
          std::sqrt(v[4]),
          std::sqrt(v[8]),
          double(m.fix_type()),
          double(m.num_sats())};
}

const std::vector<std::string> kGnssRawCols = {"gps_week",
                                               "gps_tow_s",
                                               "prn",
                                               "pseudorange_m",
                                               "pseudorange_var_m2",
                                               "range_rate_mps",
                                               "range_rate_var_m2ps2",
                                               "cn0_dbhz",
                                               "sat_x_m",
                                               "sat_y_m",
                                               "sat_z_m",
                                               "sat_vx_mps",
                                               "sat_vy_mps",
                                               "sat_vz_mps",
                                               "sat_clock_m",
                                               "sat_clock_drift_mps",
                                               "sat_range_var_m2",
                                               "group_delay_m",
                                               "ionosphere_m",
                                               "troposphere_m",
                                               "elevation_deg",
                                               "azimuth_deg",
                                               "used_in_fix"};
std::vector<double> row(const msg::GnssRaw& m, const msg::GnssSatellite& s) {
  return {double(m.gps_week()),
          m.gps_tow_s(),
          double(s.prn()),
          s.pseudorange_m(),
          s.pseudorange_variance_m2(),
          s.range_rate_mps(),
          s.range_rate_variance_m2ps2(),
          s.cn0_dbhz(),
          s.sat_position_ecef_m().x(),
          s.sat_position_ecef_m().y(),
          s.sat_position_ecef_m().z(),
          s.sat_velocity_ecef_mps().x(),
          s.sat_velocity_ecef_mps().y(),
          s.sat_velocity_ecef_mps().z(),
          s.sat_clock_bias_m(),
          s.sat_clock_drift_mps(),
          s.sat_range_variance_m2(),
          s.group_delay_m(),
          s.ionosphere_m(),
          s.troposphere_m(),
          s.elevation_deg(),
          s.azimuth_deg(),
          s.used_in_fix() ? 1.0 : 0.0};
}

// nav_<publisher>.csv in fusion::runlog's format: what the NavState carries, NaN for what it does
// not (a covariance of another size).
std::vector<double> row(const msg::NavState& m) {
  const uint32_t n = m.state_dim();
  const bool square = m.covariance().size() == std::size_t(n) * n;
  auto sd = [&](uint32_t i) {
    return i < n && square ? std::sqrt(m.covariance()[i * n + i]) : NAN;
  };
  runlog::NavRecord r;
  r.lat_deg = m.lat_deg();
  r.lon_deg = m.lon_deg();
  r.alt_m = m.alt_m();
  r.vel_ned_mps =
      nav::Vec3(m.velocity_ned_mps().x(), m.velocity_ned_mps().y(), m.velocity_ned_mps().z());
  r.qw = m.q_nb().w();
  r.qx = m.q_nb().x();
  r.qy = m.q_nb().y();
  r.qz = m.q_nb().z();
  constexpr uint32_t kNav = nav::error_state::kNavStates;
  for (uint32_t i = 0; i < kNav; ++i)
    r.std(i) = sd(i);
  if (square && n >= kNav)
    for (uint32_t i = 0; i < kNav; ++i)
      for (uint32_t j = 0; j < kNav; ++j)
        r.cov(i, j) = m.covariance()[i * n + j];
  r.gyro_bias_radps =
      nav::Vec3(m.gyro_bias_radps().x(), m.gyro_bias_radps().y(), m.gyro_bias_radps().z());
  r.accel_bias_mps2 =
      nav::Vec3(m.accel_bias_mps2().x(), m.accel_bias_mps2().y(), m.accel_bias_mps2().z());
  for (uint32_t i = 0; i < 3; ++i) {
    r.std_gyro_bias_radps(i) = sd(nav::error_state::kGyroBias + i);
    r.std_accel_bias_mps2(i) = sd(nav::error_state::kAccelBias + i);
  }
  return runlog::navValues(r);
}
const std::vector<std::string> kHeadingCols = {"heading_rad", "std_heading_rad", "roll_rad",
                                               "pitch_rad", "std_tilt_rad"};
std::vector<double> row(const msg::Heading& m) {
  return {m.heading_rad(), std::sqrt(m.heading_variance_rad2()), m.roll_rad(), m.pitch_rad(),
          std::sqrt(m.tilt_variance_rad2())};
}
std::vector<double> row(const msg::FilterHealth& m) {
  runlog::HealthRecord r;
  r.status = m.status();
  r.nis = m.nis();
  r.nis_dof = static_cast<int>(m.nis_dof());
  r.last_accepted = m.last_accepted();
  r.accepted = static_cast<int64_t>(m.accepted());
  r.rejected = static_cast<int64_t>(m.rejected());
  r.isolated = static_cast<int64_t>(m.isolated());
  r.cpu_s = m.cpu_s();
  return runlog::healthValues(r);
}

// The topics `record` names (resolved), or every published topic for "all".
std::vector<std::string> recordedTopics(const runtime::LaunchConfig& cfg, const std::string& inst) {
  std::vector<std::string> topics;
  const std::string want = cfg.components.at(inst).params.getString("record");
  if (want == "all") {
    std::set<std::string> published;
    for (const auto& [name, cc] : cfg.components)
      for (const auto& b : cc.topics)
        if (b.direction == Direction::kPublish) published.insert(b.topic);
    topics.assign(published.begin(), published.end());
  } else {
    for (const auto& t : runtime::splitList(want))
      topics.push_back(runtime::resolveTopic(t, cfg.vehicle, inst));
  }
  return topics;
}

class Recorder : public runtime::Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.subscribes_by_name = recordedTopics;
    s.summary = "records topics into a run folder in the sensor-log format, with the launch config";
    s.params = {
        ParamSpec::String("record", "all")
            .doc("comma-separated topics (relative to the vehicle, or /absolute) published by "
                 "this launch file's components, or all"),
        ParamSpec::String("output_dir", "runs")
            .outputPath()
            .validatedBy([](const std::string& p) -> std::string {
              // Found by `fusion check`, not after the vehicle started: the nearest existing
              // part of the path must be a writable folder.
              namespace fs = std::filesystem;
              fs::path q = p;
              while (!q.empty() && !fs::exists(q))
                q = q.parent_path();
              if (q.empty()) return "";
              if (!fs::is_directory(q))
                return q == fs::path(p) ? "is a file, not a folder"
                                        : "cannot be made: " + q.string() + " is a file";
              if (::access(q.c_str(), W_OK) != 0)
                return "cannot be written: " + q.string() + " is not writable";
              return "";
            })
            .doc("folder that holds the run folders"),
        ParamSpec::String("run_name", "")
            .doc("run folder name; \"\" = <vehicle>-<UTC date>-<time>"),
        ParamSpec::Double("flush_period_s", 1.0)
            .range(0.01, 3600)
            .withUnit("s")
            .doc("how often files are flushed to disk"),
        ParamSpec::Map("record_period_s")
            .doc("per topic (as in record), the period of sample time at which it is recorded: "
                 "the first sample at or after each multiple (e.g. {now/nav: 0.1} records the "
                 "IMU-rate nav_now at 10 Hz); topics not listed: every sample"),
        ParamSpec::Double("truth_rate_hz", 100)
            .range(0, 100000)
            .withUnit("Hz")
            .doc("truth.csv rate for a simulated run (at IMU sample times; 0 = none)"),
    };
    return s;
  }

  void configure() override {
    const auto& p = params();
    std::string run = p.getString("run_name");
    if (run.empty()) {
      const std::time_t now = std::time(nullptr);
      char buf[32];
      std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::gmtime(&now));
      run = vehicle() + "-" + buf;
    }
    dir_ = std::filesystem::path(p.getString("output_dir")) / run;
    std::filesystem::create_directories(dir_);
    {
      std::ofstream f(dir_ / "launch.yaml");
      f << "# effective launch configuration of this run (" << launchConfig().file << ")\n"
        << launchConfig().effective_yaml << "\n";
      if (!f) throw std::runtime_error("cannot write " + (dir_ / "launch.yaml").string());
    }
    writeScenarioFiles(p.getDouble("truth_rate_hz"));
    // Every topic a component of this file publishes: its type, QoS and publisher.
    std::map<std::string, const runtime::TopicBinding*> published;
    std::map<std::string, std::string> publisher;
    for (const auto& [inst, cc] : launchConfig().components)
      for (const auto& b : cc.topics)
        if (b.direction == Direction::kPublish && !published.count(b.topic)) {
          published[b.topic] = &b;
          publisher[b.topic] = inst;
        }
    const std::vector<std::string> topics = recordedTopics(launchConfig(), name());
    for (const auto& [t, v] : p.getMap("record_period_s")) {
      const std::string topic = runtime::resolveTopic(t, vehicle(), name());
      double period = 0;
      try {
        std::size_t used = 0;
        period = std::stod(v, &used);
        if (used != v.size()) period = 0;
      } catch (const std::exception&) {
      }
      if (!(period > 0) || !std::isfinite(period))
        throw estimation::ConfigError(name() + ".parameters.record_period_s." + t,
                                      "must be a period in seconds > 0", v);
      // A topic nobody publishes is a typo; one published but not recorded (record narrowed
      // with --set) simply has nothing to thin.
      if (!published.count(topic))
        throw estimation::ConfigError(name() + ".parameters.record_period_s." + t,
                                      "no component of this launch file publishes this topic", v);
      period_ns_[topic] = std::llround(period * 1e9);
    }
    for (const auto& topic : topics) {
      const auto it = published.find(topic);
      if (it == published.end()) {
        std::string known;
        for (const auto& [t, b] : published)
          known += (known.empty() ? "" : ", ") + t;
        throw std::invalid_argument(name() +
                                    ".parameters.record: no component of this launch file "
                                    "publishes '" +
                                    topic + "' (published: " + known + ")");
      }
      record(topic, *it->second, publisher[topic]);
    }
    log().info("recording ", streams_, " topic(s) to ", dir_.string());
    every(p.getDouble("flush_period_s"), [this] { flush(); });
  }

  // An estimator whose file stayed empty is a lasting problem of the run.
  void start() override { ran_ = true; }
  void stop() override {
    flush();
    if (!ran_) return;  // the node's start failed: no verdict on its outputs
    for (const auto& n : navs_)
      if (n.rows == 0)
        setProblem("empty " + n.file, n.file + " is empty: no estimate arrived on " + n.topic);
  }

 private:
  // record_period_s: the first sample at or after each multiple of the period (sample time, so
  // the same samples are kept whatever the delivery timing).
  struct Thin {
    int64_t period_ns;
    int64_t next_ns = std::numeric_limits<int64_t>::min();
    bool keep(int64_t t) {
      if (t < next_ns) return false;
      const int64_t q = t >= 0 ? t / period_ns : (t - period_ns + 1) / period_ns;
      next_ns = (q + 1) * period_ns;
      return true;
    }
  };
  Thin* thinner(const std::string& topic) {
    const auto it = period_ns_.find(topic);
    if (it == period_ns_.end()) return nullptr;
    thins_.push_back(std::make_unique<Thin>(Thin{it->second}));
    return thins_.back().get();
  }
  std::map<std::string, int64_t> period_ns_;
  std::vector<std::unique_ptr<Thin>> thins_;

  template <class T, class RowFn>
  void add(const std::string& topic, const runtime::QosSettings& qos, const std::string& file,
           const std::vector<std::string>& cols, RowFn fn) {
    CsvWriter* w = open(file, cols);
    Thin* thin = thinner(topic);
    subscribeTopic<T>(topic, qos, [this, w, fn, thin](const T& m) {
      if (thin && !thin->keep(m.header().stamp_ns())) return;
      write(*w, m.header().stamp_ns(), fn(m));
    });
    ++streams_;
  }

  void record(const std::string& topic, const runtime::TopicBinding& b, const std::string& pub) {
    std::string stem = topic.substr(topic.find('/') + 1);
    std::replace(stem.begin(), stem.end(), '/', '_');
    const std::string& type = b.type_name;
    using runtime::WireTraits;
    if (type == WireTraits<msg::Imu>::name) {
      add<msg::Imu>(topic, b.qos, stem + ".csv", kImuCols,
                    [](const msg::Imu& m) { return row(m); });
    } else if (type == WireTraits<msg::MagneticField>::name) {
      add<msg::MagneticField>(topic, b.qos, stem + ".csv", kMagCols,
                              [](const msg::MagneticField& m) { return row(m); });
    } else if (type == WireTraits<msg::GnssRaw>::name) {
      CsvWriter* w = open(stem + ".csv", kGnssRawCols);
      Thin* thin = thinner(topic);
      subscribeTopic<msg::GnssRaw>(topic, b.qos, [this, w, thin](const msg::GnssRaw& m) {
        if (thin && !thin->keep(m.header().stamp_ns())) return;
        for (const auto& sat : m.satellites())
          write(*w, m.header().stamp_ns(), row(m, sat));
      });
      ++streams_;
    } else if (type == WireTraits<msg::GnssFix>::name) {
      add<msg::GnssFix>(topic, b.qos, stem + ".csv", kGnssCols,
                        [](const msg::GnssFix& m) { return row(m); });
    } else if (type == WireTraits<msg::NavState>::name) {
      // Only estimates: a filter that is not aligned yet publishes "no estimate" markers.
      const std::string file = "nav_" + pub + ".csv";
      CsvWriter* w = open(file, runlog::navColumns());
      navs_.push_back({file, topic, 0});
      const std::size_t k = navs_.size() - 1;
      Thin* thin = thinner(topic);
      subscribeTopic<msg::NavState>(topic, b.qos, [this, w, k, thin](const msg::NavState& m) {
        if (m.status() != 0) return;
        if (thin && !thin->keep(m.header().stamp_ns())) return;
        ++navs_[k].rows;
        write(*w, m.header().stamp_ns(), row(m));
      });
      ++streams_;
    } else if (type == WireTraits<msg::Heading>::name) {
      add<msg::Heading>(topic, b.qos, "heading_" + pub + ".csv", kHeadingCols,
                        [](const msg::Heading& m) { return row(m); });
    } else if (type == WireTraits<msg::FilterHealth>::name) {
      add<msg::FilterHealth>(topic, b.qos, "health_" + pub + ".csv", runlog::healthColumns(),
                             [](const msg::FilterHealth& m) { return row(m); });
    } else if (type == WireTraits<msg::SyncedSample>::name) {
      auto s = std::make_shared<Sync>(Sync{
          open(stem + "_order.csv", {"stream", "interpolated"}), open(stem + "_imu.csv", kImuCols),
          open(stem + "_mag.csv", kMagCols), open(stem + "_gnss.csv", kGnssCols), nullptr, stem});
      subscribeTopic<msg::SyncedSample>(topic, b.qos,
                                        [this, s](const msg::SyncedSample& m) { onSync(*s, m); });
      ++streams_;
    } else if (type == WireTraits<msg::FusionCommand>::name) {
      return;  // commands are not data (their effect is in the locals' estimates)
    } else {
      log().warn("not recording ", topic, ": no sensor-log form for ", type);
    }
  }

  // Every simulated component's scenario goes into the run folder, with its injected faults and
  // outages in faults.csv (t_ns, end_ns, sensor, kind, detail) and its truth in truth.csv.
  void writeScenarioFiles(double truth_rate_hz) {
    std::vector<std::string> seen;
    std::vector<runlog::FaultRecord> faults;
    for (const auto& [inst, cc] : launchConfig().components) {
      const auto it = cc.params.all().find("scenario");
      if (it == cc.params.all().end()) continue;
      const auto* path = std::get_if<std::string>(&it->second);
      if (!path || path->empty() || std::find(seen.begin(), seen.end(), *path) != seen.end())
        continue;
      seen.push_back(*path);
      std::filesystem::copy_file(*path, dir_ / ("scenario_" + inst + ".yaml"),
                                 std::filesystem::copy_options::overwrite_existing);
      const scenario::Scenario sc = scenario::loadScenarioFile(*path);
      for (auto v : {sim::ImuSim(sc.trajectory, sc.imu).faults(),
                     sim::MagSim(sc.trajectory, sc.mag).faults(),
                     sim::GnssSim(sc.trajectory, sc.gnss).faults()})
        for (const auto& e : v)
          faults.push_back({e.start_ns, e.end_ns, e.sensor, e.kind, e.detail});
      if (seen.size() == 1 && truth_rate_hz > 0) writeTruth(sc, truth_rate_hz);
    }
    if (seen.size() > 1)
      log().warn("several scenarios in one launch file: truth.csv is from ", seen[0]);
    if (seen.empty()) return;
    runlog::writeFaults((dir_ / "faults.csv").string(), std::move(faults));
  }

  // truth.csv at the IMU's sample times, every k-th one for truth_rate_hz.
  void writeTruth(const scenario::Scenario& sc, double rate_hz) {
    sim::ImuSim imu(sc.trajectory, sc.imu);
    const int64_t every_k =
        std::max<int64_t>(1, std::llround(1e9 / rate_hz / static_cast<double>(imu.periodNs())));
    runlog::TruthWriter w((dir_ / "truth.csv").string());
    sim::ImuSample s;
    sim::TruthState t;
    for (int64_t k = 0; imu.next(s, &t); ++k) {
      if (k % every_k) continue;
      w.write({t.t_ns, t.pos, t.v_n, t.q_nb, t.euler, imu.gyroBiasBody(), imu.accelBiasBody()});
    }
  }

  CsvWriter* open(const std::string& file, const std::vector<std::string>& cols) {
    writers_.push_back(std::make_unique<CsvWriter>((dir_ / file).string(), cols));
    return writers_.back().get();
  }
  void write(CsvWriter& w, int64_t t, const std::vector<double>& v) {
    try {
      w.write(t, v);
      ++counter("recorded");
    } catch (const std::invalid_argument& e) {  // time going backwards on an unsynchronized topic
      ++counter("dropped_out_of_order");
      if (++warned_ <= 10) log().warn("not recorded: ", e.what());
    }
  }
  struct Sync {
    CsvWriter *order, *imu, *mag, *gnss, *gnss_raw;  // gnss_raw opened with its first epoch
    std::string stem;
  };
  void onSync(Sync& s, const msg::SyncedSample& m) {
    const int64_t t = m.header().stamp_ns();
    double stream = -1;
    if (!m.imu().empty()) {
      stream = 0;
      write(*s.imu, t, row(m.imu()[0]));
    } else if (!m.mag().empty()) {
      stream = 1;
      write(*s.mag, t, row(m.mag()[0]));
    } else if (!m.gnss().empty()) {
      stream = 2;
      write(*s.gnss, t, row(m.gnss()[0]));
    } else if (!m.gnss_raw().empty()) {
      stream = 3;
      if (!s.gnss_raw) s.gnss_raw = open(s.stem + "_gnss_raw.csv", kGnssRawCols);
      for (const auto& sat : m.gnss_raw()[0].satellites())
        write(*s.gnss_raw, t, row(m.gnss_raw()[0], sat));
    }
    write(*s.order, t, {stream, m.interpolated() ? 1.0 : 0.0});
  }
  void flush() {
    for (auto& w : writers_)
      w->flush();
  }

  std::filesystem::path dir_;
  std::vector<std::unique_ptr<CsvWriter>> writers_;
  struct NavFile {
    std::string file, topic;
    long rows;
  };
  std::vector<NavFile> navs_;
  bool ran_ = false;
  int streams_ = 0, warned_ = 0;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Recorder;
FUSION_REGISTER_COMPONENT("recorder", Recorder)
