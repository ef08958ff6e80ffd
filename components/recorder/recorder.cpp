// recorder: writes topics into a run folder in the sensor-log format
// (docs/formats/sensor-log.md), plus the effective launch configuration (launch.yaml), so every
// run can be replayed (`source: replay, file: <run folder>`) and analysed. A simulated run also
// gets its scenario files (scenario_<instance>.yaml) and faults.csv, the injected GNSS faults and
// outages (t_ns, end_ns, sensor, kind, detail).
//   imu / mag / gnss roles -> imu.csv / mag.csv / gnss.csv (replayable as they are)
//   sync role (the synchronizer's output) -> sync_imu.csv, sync_mag.csv, sync_gnss.csv and
//     sync_order.csv (t_ns, stream 0 imu / 1 mag / 2 gnss, interpolated 0/1): the merged order.
// Numbers are written in their shortest exact form, so the same samples give the same bytes.
#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/scenario.hpp"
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

class Recorder : public runtime::Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "records topics into a run folder in the sensor-log format, with the launch config";
    s.params = {
        ParamSpec::String("record", "sync")
            .doc("comma-separated roles to record (of sync, imu, mag, gnss)"),
        ParamSpec::String("output_dir", "runs")
            .outputPath()
            .doc("folder that holds the run folders"),
        ParamSpec::String("run_name", "")
            .doc("run folder name; \"\" = <vehicle>-<UTC date>-<time>"),
        ParamSpec::Double("flush_period_s", 1.0)
            .range(0.01, 3600)
            .withUnit("s")
            .doc("how often files are flushed to disk"),
    };
    s.topics = {
        {"sync", Direction::kSubscribe, runtime::WireTraits<msg::SyncedSample>::name, "sync",
         QosRole::kSensor, "synchronizer output"},
        {"imu", Direction::kSubscribe, runtime::WireTraits<msg::Imu>::name, "imu", QosRole::kSensor,
         "IMU samples"},
        {"mag", Direction::kSubscribe, runtime::WireTraits<msg::MagneticField>::name, "mag",
         QosRole::kSensor, "magnetometer samples"},
        {"gnss", Direction::kSubscribe, runtime::WireTraits<msg::GnssFix>::name, "gnss",
         QosRole::kSensor, "GNSS fixes"},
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
    writeScenarioFaults();
    std::stringstream ss(p.getString("record"));
    std::string role;
    while (std::getline(ss, role, ',')) {
      if (role == "sync") {
        order_ = open("sync_order.csv", {"stream", "interpolated"});
        sync_imu_ = open("sync_imu.csv", kImuCols);
        sync_mag_ = open("sync_mag.csv", kMagCols);
        sync_gnss_ = open("sync_gnss.csv", kGnssCols);
        subscribe<msg::SyncedSample>("sync", [this](const msg::SyncedSample& m) { onSync(m); });
      } else if (role == "imu") {
        imu_ = open("imu.csv", kImuCols);
        subscribe<msg::Imu>(
            "imu", [this](const msg::Imu& m) { write(*imu_, m.header().stamp_ns(), row(m)); });
      } else if (role == "mag") {
        mag_ = open("mag.csv", kMagCols);
        subscribe<msg::MagneticField>("mag", [this](const msg::MagneticField& m) {
          write(*mag_, m.header().stamp_ns(), row(m));
        });
      } else if (role == "gnss") {
        gnss_ = open("gnss.csv", kGnssCols);
        subscribe<msg::GnssFix>("gnss", [this](const msg::GnssFix& m) {
          write(*gnss_, m.header().stamp_ns(), row(m));
        });
      } else if (!role.empty()) {
        throw std::invalid_argument(name() + ".parameters.record: unknown role '" + role +
                                    "' (known: sync, imu, mag, gnss)");
      }
    }
    log().info("recording to ", dir_.string());
    every(p.getDouble("flush_period_s"), [this] { flush(); });
  }

  void stop() override { flush(); }

 private:
  // Every simulated component's scenario goes into the run folder, with its injected faults and
  // outages in faults.csv (t_ns, end_ns, sensor, kind, detail).
  void writeScenarioFaults() {
    std::vector<std::string> seen;
    std::vector<sim::FaultEvent> faults;
    for (const auto& [inst, cc] : launchConfig().components) {
      const auto it = cc.params.all().find("scenario");
      if (it == cc.params.all().end()) continue;
      const auto* path = std::get_if<std::string>(&it->second);
      if (!path || path->empty() || std::find(seen.begin(), seen.end(), *path) != seen.end())
        continue;
      seen.push_back(*path);
      std::filesystem::copy_file(*path, dir_ / ("scenario_" + inst + ".yaml"),
                                 std::filesystem::copy_options::overwrite_existing);
      const runtime::Scenario sc = runtime::loadScenarioFile(*path);
      for (const auto& f : sim::GnssSim(sc.trajectory, sc.gnss).faults())
        faults.push_back(f);
    }
    if (seen.empty()) return;
    std::sort(faults.begin(), faults.end(), [](const sim::FaultEvent& a, const sim::FaultEvent& b) {
      return a.start_ns < b.start_ns;
    });
    std::ofstream f(dir_ / "faults.csv");
    f << "t_ns,end_ns,sensor,kind,detail\n";
    for (const auto& e : faults)
      f << e.start_ns << ',' << e.end_ns << ',' << e.sensor << ',' << e.kind << ',' << e.detail
        << '\n';
  }
  std::unique_ptr<CsvWriter> open(const std::string& file, const std::vector<std::string>& cols) {
    return std::make_unique<CsvWriter>((dir_ / file).string(), cols);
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
  void onSync(const msg::SyncedSample& m) {
    const int64_t t = m.header().stamp_ns();
    double stream = -1;
    if (!m.imu().empty()) {
      stream = 0;
      write(*sync_imu_, t, row(m.imu()[0]));
    } else if (!m.mag().empty()) {
      stream = 1;
      write(*sync_mag_, t, row(m.mag()[0]));
    } else if (!m.gnss().empty()) {
      stream = 2;
      write(*sync_gnss_, t, row(m.gnss()[0]));
    }
    write(*order_, t, {stream, m.interpolated() ? 1.0 : 0.0});
  }
  void flush() {
    for (auto* w : {order_.get(), sync_imu_.get(), sync_mag_.get(), sync_gnss_.get(), imu_.get(),
                    mag_.get(), gnss_.get()})
      if (w) w->flush();
  }

  std::filesystem::path dir_;
  std::unique_ptr<CsvWriter> order_, sync_imu_, sync_mag_, sync_gnss_, imu_, mag_, gnss_;
  int warned_ = 0;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Recorder;
FUSION_REGISTER_COMPONENT("recorder", Recorder)
