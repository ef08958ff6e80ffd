// The sensor drivers in a Node with a recorder: every shared dataset replays through a column
// mapping, a recorded run folder replays to the same bytes, raw digital levels convert through
// the ADC model, and bad input is rejected, counted and never published.
#include <gtest/gtest.h>

#include <array>

#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include "dds_probe.hpp"
#include "fusion/nav/rotation.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/node.hpp"
#include "fusion/sim/sensor_sim.hpp"
#include "read_file.hpp"
#include "test_data.hpp"
#include "test_domain.hpp"

using namespace fusion::runtime;
namespace fsys = std::filesystem;

namespace {

const std::string kData = FUSION_TEST_DATA_DIR;
const std::string kLaunch = FUSION_TEST_LAUNCH_DIR;

long lines(const fsys::path& p) {
  const std::string s = fusion::test::readFile(p);
  return static_cast<long>(std::count(s.begin(), s.end(), '\n'));
}

struct TempDir {
  fsys::path path = fsys::temp_directory_path() /
                    ("fusion-drivers-" + std::to_string(getpid()) + "-" + std::to_string(++n));
  TempDir() { fsys::create_directories(path); }
  ~TempDir() { fsys::remove_all(path); }
  static inline int n = 0;
};

// Runs the launch text's node `all` until every file has the expected line count (header
// included) or 30 s passed, then stops it. Returns the node's end-of-run rejection summary.
std::vector<std::string> runUntil(const std::string& yaml,
                                  const std::map<fsys::path, long>& expected,
                                  const std::function<void()>& before_stop = {}) {
  fusion::test::testDomain();
  Node node(loadLaunchString(yaml, "drivers-test.yaml"), "all");
  node.start();
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (;;) {
    bool done = true;
    for (const auto& [p, n] : expected)
      done = done && fsys::exists(p) && lines(p) >= n;
    if (done || std::chrono::steady_clock::now() > end) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (before_stop) before_stop();
  node.stop();
  return node.rejections();
}

std::string recorder(const TempDir& d, const std::string& record) {
  return "  rec: {type: recorder, parameters: {record: \"" + record +
         "\", output_dir: " + d.path.string() + ", run_name: run}}\n";
}

std::vector<std::vector<double>> readCsv(const fsys::path& p) {
  std::vector<std::vector<double>> rows;
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ','))
      r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST(Drivers, XioRecordingReplaysThroughAColumnMapping) {
  TempDir d;
  std::string yaml = fusion::test::readFile(kLaunch + "/../../launch_configs/replay_xio.yaml");
  yaml = yaml.substr(0, yaml.find("  recorder:")) + recorder(d, "imu,mag") +
         "nodes:\n  all: {components: [imu, mag, rec]}\n";
  // relative paths in the file are relative to launch_configs/
  yaml = std::regex_replace(yaml, std::regex("\\.\\./tests/data"), kData);
  runUntil(yaml, {{d.path / "run/imu.csv", 13515}});
  EXPECT_EQ(lines(d.path / "run/imu.csv"), 1 + 13514);
  const long mag = lines(d.path / "run/mag.csv") - 1;
  EXPECT_GT(mag, 1000);  // the repeated magnetometer values are dropped
  EXPECT_LT(mag, 13514);
  const auto imu = readCsv(d.path / "run/imu.csv");
  EXPECT_EQ(imu[0][0], 0);
  EXPECT_EQ(imu[1][0], 10078907);  // 0.010078907 s
  // at rest at the start: the 180 deg roll mounting turns +1 g (z up) into FRD's -g
  EXPECT_NEAR(imu[0][6], -0.9970807 * 9.80665, 1e-9);
  EXPECT_NEAR(imu[0][2], 0.1517251 * M_PI / 180, 1e-12);  // y flips sign
}

TEST(Drivers, RtklibexplorerDriveReplaysImuByIndexAndPosByWhitespaceColumns) {
  TempDir d;
  std::string yaml =
      fusion::test::readFile(kLaunch + "/../../launch_configs/replay_rtklibexplorer.yaml");
  yaml = yaml.substr(0, yaml.find("  recorder:")) + recorder(d, "imu,gnss") +
         "nodes:\n  all: {components: [imu, gnss, rec]}\n";
  yaml = std::regex_replace(yaml, std::regex("\\.\\./tests/data"), kData);
  runUntil(yaml, {{d.path / "run/imu.csv", 54861}, {d.path / "run/gnss.csv", 2198}});
  EXPECT_EQ(lines(d.path / "run/imu.csv"), 1 + 54860);
  EXPECT_EQ(lines(d.path / "run/gnss.csv"), 1 + 2197);
  const auto g = readCsv(d.path / "run/gnss.csv");
  // 2025/07/08 19:34:18.499 GPST as calendar nanoseconds since 1970
  EXPECT_NEAR(g[0][0], 1752003258499000000.0, 512.0);  // (read back as a double here)
  EXPECT_NEAR(g[0][3], 1601.474 - 17.0, 1e-9);         // hMSL + geoid height
  EXPECT_NEAR(g[0][6], -0.009, 1e-12);                 // vertical velocity up 0.009 -> down -0.009
  EXPECT_EQ(g[0][13], 3);                              // RTKLIB Q 1 -> fixed RTK
  const auto imu = readCsv(d.path / "run/imu.csv");
  // tick 261916 ms (second row) -> 1752003261.729 s GPST
  EXPECT_NEAR(imu[1][0] * 1e-9, 1752003261.729, 1e-6);
  EXPECT_GT(imu.back()[0], g.back()[0] - 10e9);  // both streams cover the same drive
}

TEST(Drivers, ARecordedRunFolderReplaysToTheSameBytes) {
  TempDir first, second;
  const std::string scenario = kLaunch + "/scenarios/short_drive.yaml";
  runUntil("vehicle: a\ncomponents:\n  imu: {type: imu, parameters: {source: sim, scenario: " +
               scenario +
               ", speed: 0}}\n  gnss: {type: gnss, parameters: {source: sim, scenario: " +
               scenario + ", speed: 0}}\n" + recorder(first, "imu,gnss") +
               "nodes:\n  all: {components: [imu, gnss, rec]}\n",
           {{first.path / "run/imu.csv", 6002}, {first.path / "run/gnss.csv", 552}});
  const std::string folder = (first.path / "run").string();
  runUntil(
      "vehicle: b\ncomponents:\n  imu: {type: imu, parameters: {source: replay, file: " + folder +
          ", speed: 0}}\n  gnss: {type: gnss, parameters: {source: replay, file: " + folder +
          ", speed: 0}}\n" + recorder(second, "imu,gnss") +
          "nodes:\n  all: {components: [imu, gnss, rec]}\n",
      {{second.path / "run/imu.csv", 6002}, {second.path / "run/gnss.csv", 552}});
  EXPECT_EQ(lines(first.path / "run/imu.csv"), 6002);
  EXPECT_TRUE(fusion::test::readFile(first.path / "run/imu.csv") ==
              fusion::test::readFile(second.path / "run/imu.csv"));
  EXPECT_TRUE(fusion::test::readFile(first.path / "run/gnss.csv") ==
              fusion::test::readFile(second.path / "run/gnss.csv"));
}

TEST(Drivers, RawDigitalLevelsConvertThroughTheAdcModelAndCalibration) {
  TempDir d;
  // 16-bit unipolar, V_ref 5 V: LSB = 5/65536 V. Gyro channels 10 mV/(deg/s), null 2.5 V;
  // accel channels 0.5 V/g, null 2.5 V.
  {
    std::ofstream f(d.path / "raw_imu.csv");
    f << "t_ns,dl_0,dl_1,dl_2,dl_3,dl_4,dl_5,temperature_c\n"
      << "0,32768,32899,32768,32768,32768,26214,25\n"
      << "10000000,32768,32768,32768,32768,32768,26214,35\n";
  }
  runUntil(
      "vehicle: r\ncomponents:\n  imu:\n    type: imu\n    parameters:\n      source: raw\n"
      "      file: " +
          d.path.string() +
          "\n      units: {gyro: deg/s, accel: g}\n"
          "      adc_bits: 16\n      adc_vref_v: 5.0\n"
          "      adc_scale_factor_v_per_unit: [0.01, 0.01, 0.01, 0.5, 0.5, 0.5]\n"
          "      adc_offset_v: [2.5, 2.5, 2.5, 2.5, 2.5, 2.5]\n"
          "      adc_offset_temperature_coefficient_v_per_c: [0.001, 0, 0, 0, 0, 0]\n"
          "      speed: 0\n" +
          recorder(d, "imu") + "nodes:\n  all: {components: [imu, rec]}\n",
      {{d.path / "run/imu.csv", 3}});
  const auto r = readCsv(d.path / "run/imu.csv");
  ASSERT_EQ(r.size(), 2u);
  const double lsb = 5.0 / 65536;
  EXPECT_NEAR(r[0][2], ((32899 * lsb) - 2.5) / 0.01 * M_PI / 180, 1e-12);  // gyro y
  EXPECT_NEAR(r[0][6], ((26214 * lsb) - 2.5) / 0.5 * 9.80665, 1e-12);      // about -1 g
  // 10 degC warmer: the gyro x offset grew by 10 mV = 1 deg/s, removed by O(T)
  EXPECT_NEAR(r[1][1], ((32768 * lsb) - 2.5 - 0.01) / 0.01 * M_PI / 180, 1e-12);
}

TEST(Drivers, BadLinesAreRejectedCountedAndNeverPublished) {
  TempDir d;
  {
    std::ofstream f(d.path / "imu.csv");
    f << "t_ns,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n"
      << "0,0,0,0,0,0,-9.8\n"
      << "10,0,abc,0,0,0,-9.8\n"  // malformed number
      << "20,0,0,nan,0,0,-9.8\n"  // NaN
      << "30,0,0,0,0,0\n"         // short line
      << "40,0,0,0,0,0,-9.8\n"
      << "35,0,0,0,0,0,-9.8\n"    // time backwards
      << "50,0,0,inf,0,0,-9.8\n"  // infinite
      << "60,0,0,0,0,0,-9.8\n"
      << "65,1e10,0,0,0,0,-9.8\n"              // finite but implausible: 1e10 rad/s
      << "31536000000000070,0,0,0,0,0,-9.8\n"  // a year ahead: would make the rest go back
      << "80,0,0,0,0,0,-9.8\n";
  }
  std::map<std::string, int64_t> counters;
  fusion::test::testDomain();
  fusion::test::Collector<fusion::msg::Heartbeat> hb(fusion::test::probe(), "bad/imu/heartbeat",
                                                     defaultQos(QosRole::kHealth));
  const auto summary = runUntil(
      "vehicle: bad\ncomponents:\n  imu: {type: imu, heartbeat_period_s: 0.2, parameters: "
      "{source: replay, file: " +
          d.path.string() + ", speed: 0}}\n" + recorder(d, "imu") +
          "nodes:\n  all: {components: [imu, rec]}\n",
      {{d.path / "run/imu.csv", 5}}, [&] {
        // the heartbeat reports the rejections by reason, with degraded health
        waitFor(
            [&] {
              auto s = hb.samples();
              if (s.empty()) return false;
              const auto& m = s.back();
              counters.clear();
              for (std::size_t i = 0; i < m.counter_names().size(); ++i)
                counters[m.counter_names()[i]] = m.counter_values()[i];
              return counters["rejected"] == 7 && m.status() == 1;
            },
            std::chrono::seconds(5));
      });
  EXPECT_EQ(counters["rejected_malformed"], 2);   // "abc", the short line
  EXPECT_EQ(counters["rejected_non_finite"], 2);  // nan, inf
  EXPECT_EQ(counters["rejected_time_backwards"], 1);
  EXPECT_EQ(counters["rejected_implausible"], 1);
  EXPECT_EQ(counters["rejected_time_jump"], 1);
  EXPECT_EQ(counters["published"], 4);
  const auto r = readCsv(d.path / "run/imu.csv");
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0][0], 0);
  EXPECT_EQ(r[1][0], 40);
  EXPECT_EQ(r[2][0], 60);
  EXPECT_EQ(r[3][0], 80) << "the row after the year-ahead stamp is still taken";
  // The end-of-run summary names every refused input by reason.
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0],
            "imu: rejected 7, rejected_implausible 1, rejected_malformed 2, rejected_non_finite 2, "
            "rejected_time_backwards 1, rejected_time_jump 1");
}

TEST(Drivers, AGnssFixAtAnImplausibleHeightOrSpeedIsRejected) {
  TempDir d;
  {
    std::ofstream f(d.path / "gnss.csv");
    f << "t_ns,lat_deg,lon_deg,alt_m,vel_n_mps,vel_e_mps,vel_d_mps\n"
      << "0,47.4,8.5,400,1,0,0\n"
      << "100,47.4,8.5,4e6,1,0,0\n"  // 4000 km up
      << "200,47.4,8.5,400,1,0,0\n"
      << "300,47.4,8.5,400,9e4,0,0\n"  // 90 km/s
      << "400,47.4,8.5,400,1,0,0\n";
  }
  fusion::test::testDomain();
  const auto summary = runUntil(
      "vehicle: bad\ncomponents:\n  gnss: {type: gnss, parameters: {source: replay, file: " +
          d.path.string() + ", speed: 0}}\n" + recorder(d, "gnss") +
          "nodes:\n  all: {components: [gnss, rec]}\n",
      {{d.path / "run/gnss.csv", 4}});
  const auto r = readCsv(d.path / "run/gnss.csv");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[1][0], 200);
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0], "gnss: rejected 2, rejected_implausible 2");
}

// A replay that publishes nothing (a header-only file) is a lasting problem of the run, not a
// quiet end of stream.
TEST(Drivers, AReplayThatPublishesNothingIsAProblem) {
  TempDir d;
  std::ofstream(d.path / "mag.csv") << "t_ns,mag_x_uT,mag_y_uT,mag_z_uT\n";
  fusion::test::testDomain();
  Node node(loadLaunchString("vehicle: empty\ncomponents:\n  mag: {type: magnetometer, "
                             "parameters: {source: replay, file: " +
                                 d.path.string() +
                                 ", speed: 0}}\nnodes:\n  all: {components: "
                                 "[mag]}\n",
                             "drivers-test.yaml"),
            "all");
  node.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  node.stop();
  ASSERT_EQ(node.problems().size(), 1u);
  EXPECT_NE(node.problems()[0].find("mag: the replay ended without publishing a sample"),
            std::string::npos)
      << node.problems()[0];
}

TEST(Drivers, AMissingColumnIsRefusedAtStartNamingFileAndColumn) {
  TempDir d;
  {
    std::ofstream f(d.path / "imu.csv");
    f << "t_ns,gyro_x_radps,gyro_y_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n0,0,0,0,0,-9.8\n";
  }
  fusion::test::testDomain();
  Node node(loadLaunchString(
                "vehicle: m\ncomponents:\n  imu: {type: imu, parameters: {source: replay, file: " +
                    d.path.string() + "}}\nnodes:\n  all: {components: [imu]}\n",
                "m.yaml"),
            "all");
  try {
    node.start();
    FAIL() << "a missing column must refuse the start";
  } catch (const std::exception& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("imu.csv"), std::string::npos) << w;
    EXPECT_NE(w.find("missing column 'gyro_z_radps'"), std::string::npos) << w;
  }
}

TEST(Drivers, AnUnknownUnitOrMissingFileIsALoadError) {
  fusion::test::testDomain();
  try {
    loadLaunchString(
        "vehicle: u\ncomponents:\n  imu: {type: imu, parameters: {source: replay, "
        "file: /nonexistent/imu.csv}}\nnodes:\n  all: {components: [imu]}\n",
        "u.yaml");
    FAIL();
  } catch (const LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("file or folder not found: /nonexistent/imu.csv"),
              std::string::npos)
        << e.what();
  }
}

// Refused by the loader (`fusion check` and `launch` alike), before any node starts.
TEST(Recorder, RefusesATopicNobodyPublishesAndNamesThePublishedOnes) {
  TempDir d;
  try {
    loadLaunchString(
        "vehicle: q\ncomponents:\n  imu: {type: imu, parameters: {source: sim, "
        "scenario: " +
            kLaunch +
            "/scenarios/short_drive.yaml}}\n"
            "  rec: {type: recorder, parameters: {record: \"imu,lidar\", output_dir: " +
            d.path.string() + "}}\nnodes:\n  all: {components: [imu, rec]}\n",
        "q.yaml");
    FAIL() << "recording a topic nobody publishes must be refused";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no component of this launch file publishes 'q/lidar' "
                                         "(a heartbeat is the runtime's, not a recordable topic; "
                                         "published: q/imu)"),
              std::string::npos)
        << e.what();
  }
}

// The compass on x-io's recording against x-io Fusion's AHRS output (fusion_reference_output.csv,
// NWU Earth frame and a z-up sensor: our FRD/NED roll = roll, pitch = -pitch, heading = -yaw).
// Measured 2026-12-14 after the first 5 s: roll RMS 1.8 deg, pitch RMS 1.6 deg, heading
// |difference| median 1.6 deg, 76 % within 5 deg; the large differences are 103..128 s, where
// the reference ignores a disturbed magnetometer and holds its gyro heading (then converges
// slowly), while this compass follows the magnetometer.
TEST(Compass, AgreesWithTheXioReferenceAhrsOnItsRecording) {
  TempDir d;
  std::string yaml = fusion::test::readFile(kLaunch + "/../../launch_configs/compass_xio.yaml");
  yaml = std::regex_replace(yaml, std::regex("\\.\\./tests/data"), kData);
  yaml = std::regex_replace(yaml, std::regex("output_dir: \\.\\./runs"),
                            "output_dir: " + d.path.string());
  yaml = std::regex_replace(yaml, std::regex("run_name: compass_xio"), "run_name: run");
  runUntil(yaml, {{d.path / "run/heading_compass.csv", 2600}});
  const auto ours = readCsv(d.path / "run/heading_compass.csv");
  const auto ref = readCsv(kData + "/fusion_ahrs_xio/fusion_reference_output.csv");
  ASSERT_GT(ours.size(), 2000u);
  std::vector<double> dh;
  double sr = 0, sp = 0;
  std::size_t j = 0;
  for (const auto& o : ours) {
    const double t = o[0] * 1e-9;
    if (t < 5) continue;
    while (j + 1 < ref.size() && std::abs(ref[j + 1][0] - t) < std::abs(ref[j][0] - t))
      ++j;
    const double h = o[1] * 180 / M_PI, roll = o[3] * 180 / M_PI, pitch = o[4] * 180 / M_PI;
    dh.push_back(std::abs(std::remainder(h + ref[j][3], 360.0)));
    sr += std::pow(roll - ref[j][1], 2);
    sp += std::pow(pitch + ref[j][2], 2);
  }
  const double n = static_cast<double>(dh.size());
  std::sort(dh.begin(), dh.end());
  const double within5 =
      static_cast<double>(std::count_if(dh.begin(), dh.end(), [](double x) { return x < 5; })) / n;
  std::printf(
      "compass vs x-io AHRS: roll RMS %.2f deg, pitch RMS %.2f deg, heading median %.2f deg, "
      "%.0f %% within 5 deg (%zu samples)\n",
      std::sqrt(sr / n), std::sqrt(sp / n), dh[dh.size() / 2], 100 * within5, dh.size());
  EXPECT_LT(std::sqrt(sr / n), 3.0);
  EXPECT_LT(std::sqrt(sp / n), 3.0);
  EXPECT_LT(dh[dh.size() / 2], 3.0);
  EXPECT_GT(within5, 0.7);
}

// The ahrs component on x-io's recording (launch_configs/ahrs_xio.yaml, defaults only) against
// x-io Fusion's AHRS, with the issue's criteria: outside 95-135 s and after 5 s, heading within
// 5 deg of Fusion's >= 95 % of the time; during 100-135 s (a magnetic disturbance, which pulls
// Fusion's own output off) no excursion over 10 deg from the gyro-held heading (the published
// attitude at 100 s carried by the recording's raw gyro). tests/unit/test_ahrs.cpp checks the
// core alone with its own bias; this runs the driver -> synchronizer -> ahrs -> recorder chain.
TEST(Ahrs, HoldsThroughTheDisturbanceOnTheXioRecording) {
  TempDir d;
  std::string yaml = fusion::test::readFile(kLaunch + "/../../launch_configs/ahrs_xio.yaml");
  yaml = std::regex_replace(yaml, std::regex("\\.\\./tests/data"), kData);
  yaml = std::regex_replace(yaml, std::regex("output_dir: \\.\\./runs"),
                            "output_dir: " + d.path.string());
  yaml = std::regex_replace(yaml, std::regex("run_name: ahrs_xio"), "run_name: run");
  runUntil(yaml, {{d.path / "run/heading_ahrs.csv", 13000}});
  const auto ours = readCsv(d.path / "run/heading_ahrs.csv");
  const auto ref = readCsv(kData + "/fusion_ahrs_xio/fusion_reference_output.csv");
  const auto raw = readCsv(kData + "/fusion_ahrs_xio/sensor_data.csv");
  ASSERT_GT(ours.size(), 13000u);
  std::vector<double> dh;
  std::size_t j = 0, k = 0;
  double hold_max = 0, t_held = 0;
  bool holding = false;
  fusion::nav::Quat held;
  constexpr double kD = M_PI / 180;
  for (const auto& o : ours) {
    const double t = o[0] * 1e-9;
    while (j + 1 < ref.size() && std::abs(ref[j + 1][0] - t) < std::abs(ref[j][0] - t))
      ++j;
    if (t >= 5 && (t < 95 || t > 135))
      dh.push_back(std::abs(std::remainder(o[1] / kD + ref[j][3], 360.0)));
    if (!holding && t >= 100) {
      holding = true;
      held = fusion::nav::quaternionFromEuler({o[1], o[4], o[3]});
      t_held = t;
      while (k < raw.size() && raw[k][0] <= t + 1e-6)
        ++k;
    }
    if (holding && t <= 135) {
      for (; k < raw.size() && raw[k][0] <= t + 1e-6; ++k) {  // sensor z-up -> FRD
        held = fusion::nav::integrateQuaternion(
            held, fusion::nav::Vec3(raw[k][1], -raw[k][2], -raw[k][3]) * kD, raw[k][0] - t_held);
        t_held = raw[k][0];
      }
      const double gyro = fusion::nav::eulerFromQuaternion(held).yaw;
      hold_max = std::max(hold_max, std::abs(std::remainder(o[1] - gyro, 2 * M_PI)) / kD);
    }
  }
  const double within5 =
      static_cast<double>(std::count_if(dh.begin(), dh.end(), [](double x) { return x < 5; })) /
      static_cast<double>(dh.size());
  std::printf(
      "ahrs component vs x-io Fusion: %.1f %% within 5 deg outside 95-135 s; 100-135 s: "
      "max %.2f deg from the gyro-held heading\n",
      100 * within5, hold_max);
  EXPECT_GE(within5, 0.95);
  EXPECT_LT(hold_max, 10);
}

namespace {
fusion::msg::SyncedSample syncedImu(int64_t t, const Eigen::Vector3d& w, const Eigen::Vector3d& f,
                                    double var_gyro = 0, double var_accel = 0) {
  fusion::msg::SyncedSample s;
  s.header().stamp_ns(t);
  s.stream("imu");
  fusion::msg::Imu m;
  m.header().stamp_ns(t);
  std::array<double, 9> cg{}, ca{};
  for (std::size_t i = 0; i < 3; ++i) {
    cg[4 * i] = var_gyro;
    ca[4 * i] = var_accel;
  }
  m.angular_rate_covariance(cg);
  m.specific_force_covariance(ca);
  m.angular_rate_radps().x(w.x());
  m.angular_rate_radps().y(w.y());
  m.angular_rate_radps().z(w.z());
  m.specific_force_mps2().x(f.x());
  m.specific_force_mps2().y(f.y());
  m.specific_force_mps2().z(f.z());
  s.imu().push_back(m);
  return s;
}
// The synchronizer's message: samples in stamp order.
fusion::msg::SyncedBatch batch(std::vector<fusion::msg::SyncedSample> samples) {
  fusion::msg::SyncedBatch b;
  if (!samples.empty()) b.header().stamp_ns(samples.back().header().stamp_ns());
  b.samples(std::move(samples));
  return b;
}
fusion::msg::SyncedSample syncedGnss(int64_t t, const fusion::sim::GnssSample& g) {
  fusion::msg::SyncedSample s;
  s.header().stamp_ns(t);
  s.stream("gnss");
  fusion::msg::GnssFix m;
  m.header().stamp_ns(t);
  m.lat_deg(g.pos.lat_rad * 180 / M_PI);
  m.lon_deg(g.pos.lon_rad * 180 / M_PI);
  m.alt_m(g.pos.h_m);
  m.velocity_ned_mps().x(g.v_n.x());
  m.velocity_ned_mps().y(g.v_n.y());
  m.velocity_ned_mps().z(g.v_n.z());
  std::array<double, 9> cp{}, cv{};
  for (int i = 0; i < 3; ++i) {
    cp[static_cast<std::size_t>(4 * i)] = g.pos_std_m[i] * g.pos_std_m[i];
    cv[static_cast<std::size_t>(4 * i)] = g.vel_std_mps[i] * g.vel_std_mps[i];
  }
  m.position_covariance_ned(cp);
  m.velocity_covariance_ned(cv);
  s.gnss().push_back(m);
  return s;
}

// The probes of the ins_filter `f` of vehicle `car`: its input, its estimates and its heartbeat.
struct FilterProbes {
  fusion::test::Injector<fusion::msg::SyncedBatch> in{fusion::test::probe(), "car/sync",
                                                      defaultQos(QosRole::kSensor)};
  fusion::test::Collector<fusion::msg::NavState> nav{fusion::test::probe(), "car/f/nav",
                                                     defaultQos(QosRole::kEstimate)};
  fusion::test::Collector<fusion::msg::Heartbeat> hb{fusion::test::probe(), "car/f/heartbeat",
                                                     defaultQos(QosRole::kHealth)};
  /// True once `node`'s filter and every probe have matched (waited up to 10 s each).
  bool matched(Node& node) {
    return in.waitMatched() &&
           waitFor(
               [&] { return node.matched("f", "in") > 0 && nav.matched() > 0 && hb.matched() > 0; },
               std::chrono::seconds(10));
  }
};

// Feeds a simulated IMU and GNSS to `in` in stamp order, in batches of 1 to 7 samples (as the
// synchronizer sends what one release gives), pausing 5 ms every 50 IMU samples (to stay below
// the history depth); each IMU sample's rate goes through each(k, w) first (k from 0).
struct Fed {
  int64_t last_t_ns = 0;
  fusion::sim::TruthState truth;  // at the last IMU sample
};
Fed feed(fusion::test::Injector<fusion::msg::SyncedBatch>& in, fusion::sim::ImuSim& imu,
         fusion::sim::GnssSim& gnss, const std::function<void(int, Eigen::Vector3d&)>& each) {
  Fed f;
  fusion::sim::ImuSample s;
  fusion::sim::GnssSample g;
  bool have_g = gnss.next(g);
  std::vector<fusion::msg::SyncedSample> pending;
  for (int k = 0; imu.next(s, &f.truth); ++k) {
    Eigen::Vector3d w = s.gyro_radps;
    each(k, w);
    pending.push_back(syncedImu(s.t_ns, w, s.accel_mps2));
    while (have_g && g.t_ns <= s.t_ns) {
      pending.push_back(syncedGnss(g.t_ns, g));
      have_g = gnss.next(g);
    }
    if (pending.size() > static_cast<std::size_t>(k % 7)) {
      in.write(batch(std::move(pending)));
      pending.clear();
    }
    f.last_t_ns = s.t_ns;
    if (k % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!pending.empty()) in.write(batch(std::move(pending)));
  return f;
}
}  // namespace

// The local filter against bad sensor input: a NaN IMU sample is rejected before the EKF, a
// frozen GNSS receiver (the same fix again while moving) is caught, and the estimate stays
// finite and close to the truth.
TEST(InsFilter, RejectsNaNImuSamplesAndAFrozenReceiver) {
  fusion::test::testDomain();
  Node node(loadLaunchString(R"(vehicle: car
components:
  f: {type: ins_filter, heartbeat_period_s: 0.2, parameters: {aiding: gnss, alignment_s: 5,
      heading_source: param, initial_heading_deg: 30}}
nodes:
  n: {components: [f]}
)",
                             "f.yaml"),
            "n");
  node.start();
  FilterProbes p;
  ASSERT_TRUE(p.matched(node));
  fusion::sim::TrajectoryConfig tc;
  tc.start = fusion::nav::wgs84::fromDegrees(47.4, 8.5, 400);
  tc.heading_rad = 30 * M_PI / 180;
  fusion::sim::Segment still{"stationary", 6.0}, go{"accelerate", 8.0, 1.5};
  tc.segments = {still, go, fusion::sim::Segment{"cruise", 8.0}};
  fusion::sim::ImuSim imu(tc, fusion::sim::ImuSimConfig{});
  fusion::sim::GnssSimConfig gc;
  gc.freezes = {{15.0, 2.0}};
  fusion::sim::GnssSim gnss(tc, gc);
  const Fed fed = feed(p.in, imu, gnss, [](int k, Eigen::Vector3d& w) {
    if (k == 899) w.x() = NAN;  // one corrupt IMU sample while moving
  });
  std::map<std::string, int64_t> c;
  ASSERT_TRUE(waitFor(
      [&] {
        const auto h = p.hb.samples();
        if (h.empty()) return false;
        c.clear();
        for (std::size_t i = 0; i < h.back().counter_names().size(); ++i)
          c[h.back().counter_names()[i]] = h.back().counter_values()[i];
        return c["imu_rejected"] >= 1 && c["gnss_rejected_frozen"] >= 15;
      },
      std::chrono::seconds(10)));
  node.stop();
  EXPECT_EQ(c["imu_rejected"], 1);
  EXPECT_GE(c["gnss_rejected_frozen"], 15);  // 2 s of frozen 10 Hz fixes, minus the first
  ASSERT_FALSE(p.nav.samples().empty());
  const auto last = p.nav.samples().back();
  const auto est = fusion::nav::wgs84::fromDegrees(last.lat_deg(), last.lon_deg(), last.alt_m());
  EXPECT_LT(fusion::nav::wgs84::geodeticToNed(est, fed.truth.pos).head<2>().norm(), 3.0);
}

namespace {

const std::string kGeonet = kData + "/rtklib_geonet_0759_3040/";

std::string rinexLaunch(const std::string& obs, const std::string& out_dir,
                        const std::string& extra = "") {
  return "vehicle: rx\ncomponents:\n  gnss:\n    type: gnss\n    parameters: {source: rinex, "
         "file: " +
         obs + ", navigation_file: " + kGeonet + "07590920.05n, speed: 0" + extra +
         "}\n  recorder: {type: recorder, parameters: {record: \"gnss,gnss_raw\", output_dir: " +
         out_dir + ", run_name: r}}\nnodes:\n  all: {components: [gnss, recorder]}\n";
}

}  // namespace

TEST(Drivers, RinexSourceSolvesEveryEpochAsRtklibAndPublishesTheRawMeasurements) {
  TempDir d;
  const fsys::path run = d.path / "r";
  runUntil(rinexLaunch(kGeonet + "07590920.05o", d.path.string()),
           {{run / "gnss.csv", 116}, {run / "gnss_raw.csv", 949}});
  const auto fixes = readCsv(run / "gnss.csv");
  ASSERT_EQ(fixes.size(), 115u);  // RTKLIB has 115 too: the last 5 epochs' geometry is too poor
  // RTKLIB's brdc+saas solutions, in the same order.
  std::vector<Eigen::Vector3d> rtk;
  std::istringstream in(fusion::test::readFile(kGeonet + "spp_0759_ecef_iono_tropo.pos"));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ls(line);
    std::string day, time;
    Eigen::Vector3d x;
    ls >> day >> time >> x.x() >> x.y() >> x.z();
    rtk.push_back(x);
  }
  ASSERT_EQ(rtk.size(), fixes.size());
  double worst = 0;
  for (std::size_t k = 0; k < fixes.size(); ++k) {
    const auto& f = fixes[k];
    const Eigen::Vector3d x =
        fusion::nav::wgs84::geodeticToEcef(fusion::nav::wgs84::fromDegrees(f[1], f[2], f[3]));
    worst = std::max(worst, (x - rtk[k]).norm());
    // Stamped at the true reception time on UTC: the 30-s grid (GPST - 13 s) moved by the
    // receiver clock's bias (under a millisecond for this steered clock), never by more.
    const double t_s = static_cast<double>(f[0]) * 1e-9;
    const double off = std::fmod(t_s + 13.0, 30.0);
    EXPECT_LT(std::min(off, 30.0 - off), 2e-3) << "fix " << k;
    EXPECT_GT(f[7], 0.5);   // std_n_m: the solution's own covariance, not a default
    EXPECT_GE(f[14], 4.0);  // satellites used
  }
  EXPECT_LT(worst, 0.01) << "the driver's fixes against RTKLIB's";
  // The raw stream: every satellite with an ephemeris at every epoch, its state and weights.
  const auto raw = readCsv(run / "gnss_raw.csv");
  ASSERT_EQ(raw.size(), 948u);
  int used = 0;
  for (const auto& r : raw) {
    const Eigen::Vector3d sat(r[9], r[10], r[11]);
    EXPECT_GT(sat.norm(), 2.5e7);
    EXPECT_LT(sat.norm(), 2.7e7);
    if (r[23] == 1.0) {
      ++used;
      EXPECT_GT(r[5], 0.0);                // pseudorange variance
      EXPECT_GE(r[21], 15.0);              // elevation above the mask
      EXPECT_DOUBLE_EQ(r[17], 2.4 * 2.4);  // URA of the broadcast accuracy
    }
  }
  EXPECT_GT(used, 700);
}

TEST(Drivers, ABrokenRinexFileIsALaunchFileProblemWithItsLineAndColumn) {
  TempDir d;
  std::string text = fusion::test::readFile(kGeonet + "07590920.05o");
  std::size_t pos = 0;
  for (int line = 1; line < 19; ++line)
    pos = text.find('\n', pos) + 1;
  text[pos + 20] = 'x';  // inside G03's C1 value of the first epoch
  std::ofstream(d.path / "bad.05o") << text;
  fusion::test::testDomain();
  // Found by `fusion check` (the launch loader), in the RINEX file's own line and column.
  try {
    loadLaunchString(rinexLaunch((d.path / "bad.05o").string(), d.path.string()), "rx.yaml");
    FAIL() << "a malformed RINEX file must be a launch-file problem";
  } catch (const LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("components.gnss.parameters.file"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.05o:19:19: expected an observation value"),
              std::string::npos)
        << e.what();
  }
  // A navigation file that is not one is a load-time (fusion check) error.
  try {
    loadLaunchString(
        "vehicle: rx\ncomponents:\n  gnss: {type: gnss, parameters: {source: rinex, file: " +
            kGeonet + "07590920.05o, navigation_file: " + kGeonet +
            "07590920.05o}}\nnodes:\n  all: {components: [gnss]}\n",
        "rx.yaml");
    FAIL();
  } catch (const LaunchError& e) {
    EXPECT_NE(
        std::string(e.what()).find("07590920.05o:1:21: file type 'O' is not a GPS navigation file"),
        std::string::npos)
        << e.what();
  }
}

TEST(Drivers, ARinexReplayWithoutASingleFixIsAProblem) {
  TempDir d;
  fusion::test::testDomain();
  Node node(loadLaunchString(
                rinexLaunch(kGeonet + "07590920.05o", d.path.string(), ", max_gdop: 1"), "rx.yaml"),
            "all");
  node.start();
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < end && !(fsys::exists(d.path / "r" / "gnss_raw.csv") &&
                                                     lines(d.path / "r" / "gnss_raw.csv") >= 949))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  node.stop();
  bool found = false;
  for (const auto& p : node.problems())
    found = found || p.find("gnss: the RINEX replay ended without a single fix (120 epochs") !=
                         std::string::npos;
  EXPECT_TRUE(found) << (node.problems().empty() ? std::string("no problem") : node.problems()[0]);
}

namespace {

// One GNSS-aided ins_filter `f` of vehicle `car`, heading from its parameters, heartbeat 5 Hz.
const char* const kOneInsFilter = R"(vehicle: car
components:
  f: {type: ins_filter, heartbeat_period_s: 0.2, parameters: {aiding: gnss, alignment_s: 5,
      heading_source: param}}
nodes:
  n: {components: [f]}
)";

// The newest heartbeat's counter `name` once it reaches at_least (waited up to 10 s), else -1.
int64_t awaitCounter(fusion::test::Collector<fusion::msg::Heartbeat>& hb, const std::string& name,
                     int64_t at_least) {
  int64_t v = -1;
  const bool reached = waitFor(
      [&] {
        const auto h = hb.samples();
        v = h.empty() ? -1 : fusion::test::counterOf(h.back(), name);
        return v >= at_least;
      },
      std::chrono::seconds(10));
  return reached ? v : -1;
}

}  // namespace

// Two descriptions of one IMU that disagree: the samples' covariance (the driver's noise density
// squared times its rate) says 0.02 deg/s/rtHz of gyro noise at the 250 Hz the stamps show, the
// filter's process noise assumes its default 0.005: warned once and counted; the accelerometer,
// described alike on both sides, is not.
TEST(InsFilter, WarnsWhenItsImuNoiseDisagreesWithTheSamplesCovariance) {
  fusion::test::testDomain();
  Node node(loadLaunchString(kOneInsFilter, "f.yaml"), "n");
  node.start();
  FilterProbes p;
  ASSERT_TRUE(p.matched(node));
  const double rate = 250, ng = 0.02 * M_PI / 180, na = 0.0006;
  for (int k = 0; k < 400; ++k) {
    const int64_t t = 1'000'000'000 + int64_t{k} * 4'000'000 + 370'000;  // 250 Hz, off the grid
    p.in.write(batch({syncedImu(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -9.81),
                                ng * ng * rate, na * na * rate)}));
    if (k % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GE(awaitCounter(p.hb, "imu_noise_mismatch", 1), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  node.stop();
  EXPECT_EQ(fusion::test::counterOf(p.hb.samples().back(), "imu_noise_mismatch"), 1)
      << "the gyro only, once";
}

// Before alignment the filter publishes a "no estimate" marker at each grid time its IMU stream
// passes. A jump of the stamps by a day (a corrupt clock the synchronizer let through) must not
// become 864,000 markers published one by one: the hole is counted and warned, the markers go on
// from the new time.
TEST(InsFilter, AStampJumpBeforeAlignmentIsCountedNotFilledWithMarkers) {
  fusion::test::testDomain();
  Node node(loadLaunchString(kOneInsFilter, "f.yaml"), "n");
  node.start();
  FilterProbes p;
  ASSERT_TRUE(p.matched(node));
  const int64_t day = 86'400'000'000'000;
  auto t_of = [&](int k) {  // 250 Hz, off the grid; the day's jump after sample 100
    return 1'000'000'000 + int64_t{k} * 4'000'000 + 370'000 + (k >= 100 ? day : 0);
  };
  for (int k = 0; k < 200; ++k) {
    p.in.write(batch({syncedImu(t_of(k), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -9.81))}));
    if (k % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const int64_t skipped = awaitCounter(p.hb, "markers_skipped_time_jump", 1);
  ASSERT_GT(skipped, 0) << "no jump counted";
  // The markers: 1.0 .. 1.3 s before the jump, then from the new time on (at most 20 in all).
  // A bound, not a timing: the whole suite on 2 cores once took longer than 5 s here.
  ASSERT_TRUE(waitFor([&] { return p.nav.samples().size() >= 5; }, std::chrono::seconds(20)));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  node.stop();
  const auto m = p.nav.samples();
  EXPECT_LE(m.size(), 20u);
  EXPECT_EQ(skipped, day / 100'000'000);  // the day at 10 Hz
  int64_t prev = 0;
  for (const auto& s : m) {
    const int64_t t = s.header().stamp_ns();
    EXPECT_NE(s.status(), 0) << "not aligned: markers only";
    EXPECT_EQ(t % 100'000'000, 0) << "on the 10 Hz grid";
    EXPECT_TRUE(t < t_of(100) - day + 100'000'000 || t >= t_of(100)) << t;
    EXPECT_GT(t, prev);
    prev = t;
  }
}

// Fusion-reset mode with a master that never sends (its node is in the launch file but not
// running): at the master's first grid time after alignment the filter waits for the command,
// holding its input; after master_timeout_s of wall time it presumes the master dead, says so,
// counts it once, and goes on with every held sample, publishing estimates to the end of the
// data.
TEST(InsFilter, AMasterThatNeverSendsIsPresumedDeadAfterItsTimeoutAndTheFilterGoesOn) {
  fusion::test::testDomain();
  Node node(loadLaunchString(R"(vehicle: car
components:
  f: {type: ins_filter, heartbeat_period_s: 0.2, parameters: {aiding: gnss, alignment_s: 5,
      heading_source: param, initial_heading_deg: 30, master_timeout_s: 0.5}}
  m: {type: integration_filter, parameters: {locals: f, betas: [1.0], mode: fusion_reset,
      rate_hz: 1}}
nodes:
  n: {components: [f]}
  master: {components: [m]}
)",
                             "f.yaml"),
            "n");
  node.start();
  FilterProbes p;
  ASSERT_TRUE(p.matched(node));
  fusion::sim::TrajectoryConfig tc;
  tc.start = fusion::nav::wgs84::fromDegrees(47.4, 8.5, 400);
  tc.heading_rad = 30 * M_PI / 180;
  tc.segments = {fusion::sim::Segment{"stationary", 12.0}};
  fusion::sim::ImuSimConfig ic;
  ic.clock = {0.00037, 0.0002};  // off every grid, with jitter
  fusion::sim::ImuSim imu(tc, ic);
  fusion::sim::GnssSim gnss(tc, fusion::sim::GnssSimConfig{});
  // When the stream stopped at the master's grid time 6 s, and when it went on past it.
  using Clock = std::chrono::steady_clock;
  std::optional<Clock::time_point> stopped_at, went_on_at;
  auto watch = [&] {
    const auto m = p.nav.samples();
    if (m.empty()) return;
    const int64_t newest = m.back().header().stamp_ns();
    if (!stopped_at && newest >= 6'000'000'000) stopped_at = Clock::now();
    if (!went_on_at && newest > 6'000'000'000) went_on_at = Clock::now();
  };
  const int64_t last_t = feed(p.in, imu, gnss, [&](int k, Eigen::Vector3d&) {
                           if (k % 10 == 0) watch();
                         }).last_t_ns;
  ASSERT_TRUE(waitFor(
      [&] {
        watch();
        return went_on_at.has_value();
      },
      std::chrono::seconds(10)))
      << "the filter did not go on after the timeout";
  ASSERT_TRUE(stopped_at.has_value());
  const double held_s = std::chrono::duration<double>(*went_on_at - *stopped_at).count();
  // The filter's own count says it waited the timeout out (it is 0 when it goes on early). The
  // hold as this thread saw it is a check only when it saw the stream stopped: a loaded machine
  // can keep this thread off the CPU for the whole 0.5 s (seen once in a CI run), and then both
  // instants are the same poll.
  EXPECT_EQ(awaitCounter(p.hb, "master_wait_timeouts", 1), 1);
  if (held_s > 0) {
    EXPECT_GE(held_s, 0.45) << "went on before master_timeout_s (0.5 s)";
  }
  EXPECT_LT(held_s, 5.0);
  // Every grid time up to the last sample is published, estimates from the alignment on.
  const int64_t last_grid = last_t / 100'000'000 * 100'000'000;
  ASSERT_TRUE(waitFor(
      [&] {
        const auto m = p.nav.samples();
        return !m.empty() && m.back().header().stamp_ns() >= last_grid - 100'000'000;
      },
      std::chrono::seconds(10)))
      << "the filter did not publish to the end of the data";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  node.stop();
  const auto m = p.nav.samples();
  int estimates = 0;
  for (const auto& x : m)
    estimates += x.status() == 0;
  EXPECT_GT(estimates, 50);  // from about 5 s to 12 s at 10 Hz
  EXPECT_EQ(fusion::test::counterOf(p.hb.samples().back(), "master_wait_timeouts"), 1)
      << "presumed dead once: no more waits until a command comes";
}
