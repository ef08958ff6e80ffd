// `fusion calibrate` and `fusion allan` end to end: a simulated six-position accelerometer log
// with known errors -> calibration file -> the imu driver replays the same log with it as
// `calibration_file` and its output is the truth; a manoeuvre that misses an axis is refused and
// writes nothing; a static log's Allan fit gives the simulated noise within 10 %.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "fusion/sensors/error_model.hpp"
#include "launch_to_end.hpp"
#include "process.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;
namespace fsn = fusion::sensors;
using fsn::Vec3;

namespace {

const std::string kFusion = FUSION_CLI;

// The three numbers of `key: [a, b, c]` in a YAML text (the first occurrence after `from`).
std::vector<double> listAfter(const std::string& text, const std::string& key,
                              std::size_t from = 0) {
  const std::size_t k = text.find(key + ": [", from);
  if (k == std::string::npos) return {};
  std::istringstream in(text.substr(k + key.size() + 3));
  std::vector<double> v;
  double x;
  char sep;
  while (in >> x) {
    v.push_back(x);
    if (!(in >> sep) || sep == ']') break;
  }
  return v;
}

// Six 2 s positions at 100 Hz, each axis up and down; gyro at rest.
void writeSixPositionLog(const fsys::path& dir, const fsn::TriadCalibration& cal,
                         const std::vector<int>& axes) {
  fsys::create_directories(dir);
  std::ofstream imu(dir / "imu.csv"), table(dir / "table.csv");
  imu << "t_ns,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
  table << "t_ns,end_ns,x,y,z\n";
  imu.precision(12);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0, 0.005);
  int64_t t = 0;
  for (int axis : axes)
    for (double sign : {-1.0, 1.0}) {
      Vec3 f = Vec3::Zero();
      f[axis] = -sign * 9.80665;
      table << t << ',' << t + 2'000'000'000 << ',' << f.x() << ',' << f.y() << ',' << f.z()
            << '\n';
      for (int k = 0; k < 200; ++k, t += 10'000'000) {
        const Vec3 raw = cal.corrupt(f) + Vec3(noise(rng), noise(rng), noise(rng));
        imu << t << ",0,0,0," << raw.x() << ',' << raw.y() << ',' << raw.z() << '\n';
      }
      t += 1'000'000'000;  // turning the table: not in any window
    }
}

}  // namespace

TEST(CalibrateCli, SixPositionFileMakesTheReplayedImuReadTheTruth) {
  fusion::test::testDomain();
  const fsys::path dir = "/tmp/fusion-calib-" + std::to_string(getpid());
  fsys::remove_all(dir);
  fsn::TriadErrors e;
  e.scale_factor_error = Vec3(3e-3, -2e-3, 1e-3);
  e.d_xy = 2e-3;
  e.d_yz = -1.5e-3;
  e.d_zx = 1e-3;
  e.bias = Vec3(0.08, -0.05, 0.12);
  writeSixPositionLog(dir / "log", fsn::TriadCalibration(e), {0, 1, 2});
  Process cal({kFusion, "calibrate", "accel", (dir / "log").string(), "--out",
               (dir / "calib.yaml").string()},
              (dir / "calibrate.log").string());
  const auto st = cal.wait(60s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << cal.log();
  const std::string y = fusion::test::readFile(dir / "calib.yaml");
  const auto bias = listAfter(y, "accel_bias_mps2");
  const auto bias_std = listAfter(y, "accel_bias_mps2", y.find("std:"));
  ASSERT_EQ(bias.size(), 3u) << y;
  ASSERT_EQ(bias_std.size(), 3u) << y;
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(bias[i], e.bias[i], 3 * bias_std[i]) << i << "\n" << y;
  const auto sf = listAfter(y, "accel_scale_factor_error_ppm");
  ASSERT_EQ(sf.size(), 3u);
  EXPECT_NEAR(sf[0], 3000, 100);

  // The imu driver replays the raw log with the file: its output is the truth.
  std::ofstream(dir / "replay.yaml")
      << "vehicle: calib\ncomponents:\n"
      << "  imu: {type: imu, parameters: {source: replay, file: " << (dir / "log").string()
      << ", speed: 0, calibration_file: " << (dir / "calib.yaml").string() << "}}\n"
      << "  recorder: {type: recorder, parameters: {record: imu, run_name: out}}\n"
      << "nodes:\n  all: {components: [imu, recorder]}\n";
  fusion::test::launchToEnd((dir / "replay.yaml").string(), (dir / "run").string());
  if (HasFailure()) return;
  std::ifstream rec(dir / "run" / "out" / "imu.csv");
  std::string line;
  std::getline(rec, line);
  double worst = 0;
  long n = 0;
  while (std::getline(rec, line)) {
    std::vector<double> v;
    std::istringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');)
      v.push_back(std::stod(f));
    const Vec3 a(v[4], v[5], v[6]);
    // Every position is +-g along one axis: the other two read 0 after calibration.
    int big = 0;
    a.cwiseAbs().maxCoeff(&big);
    for (int i = 0; i < 3; ++i)
      if (i != big) worst = std::max(worst, std::abs(a[i]));
    worst = std::max(worst, std::abs(std::abs(a[big]) - 9.80665));
    ++n;
  }
  EXPECT_EQ(n, 1200);
  EXPECT_LT(worst, 0.03) << "calibrated output off the truth by more than 6 sigma of the noise";

  // A key set both in the launch file and in the calibration file is refused.
  Process both({kFusion, "check", (dir / "replay.yaml").string(), "--set",
                "components.imu.parameters.accel_bias_mps2=[0, 0, 0]"},
               (dir / "check.log").string());
  const auto bs = both.wait(30s);
  ASSERT_TRUE(bs && WIFEXITED(*bs));
  EXPECT_NE(WEXITSTATUS(*bs), 0);
  EXPECT_NE(both.log().find("also set in the launch file"), std::string::npos) << both.log();
  fsys::remove_all(dir);
}

// A rate table with a temperature sweep (gyro) and a magnetometer turned through all
// orientations (mag), through the command line: every value within 3 sigma of the truth.
TEST(CalibrateCli, GyroRateTableWithTemperatureAndMagnetometerEllipsoid) {
  const fsys::path dir = "/tmp/fusion-calib-gm-" + std::to_string(getpid());
  fsys::remove_all(dir);
  fsys::create_directories(dir / "gyro");
  fsys::create_directories(dir / "mag");
  const double kDeg = M_PI / 180;
  fsn::TriadErrors e;  // the seed's rate-gyro table
  e.d_xy = 0.53 * kDeg;
  e.d_xz = 0.018 * kDeg;
  e.d_yx = 0.29 * kDeg;
  e.d_yz = -0.60 * kDeg;
  e.d_zx = 0.32 * kDeg;
  e.d_zy = 0.84 * kDeg;
  e.scale_factor_error = Vec3(-1.22e-2, -6.77e-3, -7.55e-3);
  e.bias = Vec3(-0.51, -9.2e-3, -1.25e-2) * kDeg;
  const Vec3 aT = Vec3(0.002, -0.001, 0.0005) * kDeg;
  const fsn::TriadCalibration cal(e);
  std::mt19937_64 rng(6);
  std::normal_distribution<double> noise(0, 0.02 * kDeg);
  {
    std::ofstream imu(dir / "gyro" / "imu.csv"), table(dir / "gyro" / "table.csv");
    imu << "t_ns,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2,"
           "temperature_c\n";
    table << "t_ns,end_ns,x,y,z\n";
    imu.precision(12);
    table.precision(12);
    int64_t t = 0;
    for (int axis = 0; axis < 3; ++axis)
      for (double rate : {-90.0, -30.0, 0.0, 30.0, 90.0}) {
        Vec3 w = Vec3::Zero();
        w[axis] = rate * kDeg;
        table << t << ',' << t + 3'000'000'000 << ',' << w.x() << ',' << w.y() << ',' << w.z()
              << '\n';
        for (int k = 0; k < 300; ++k, t += 10'000'000) {
          const double T = 10 + 30.0 * k / 300;
          const Vec3 raw =
              cal.corrupt(w + aT * (T - 25)) + Vec3(noise(rng), noise(rng), noise(rng));
          imu << t << ',' << raw.x() << ',' << raw.y() << ',' << raw.z() << ",0,0,-9.8," << T
              << '\n';
        }
      }
  }
  Process g({kFusion, "calibrate", "gyro", (dir / "gyro").string(), "--out",
             (dir / "gyro.yaml").string(), "--temperature"},
            (dir / "gyro.log").string());
  auto st = g.wait(60s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << g.log();
  std::string y = fusion::test::readFile(dir / "gyro.yaml");
  auto check = [&](const std::string& key, const std::vector<double>& truth) {
    const auto v = listAfter(y, key), sd = listAfter(y, key, y.find("std:"));
    ASSERT_EQ(v.size(), truth.size()) << key << "\n" << y;
    ASSERT_EQ(sd.size(), truth.size()) << key << "\n" << y;
    for (std::size_t i = 0; i < v.size(); ++i)
      EXPECT_NEAR(v[i], truth[i], 3 * sd[i] + 1e-9) << key << "[" << i << "]";
  };
  check("gyro_bias_dps", {-0.51, -9.2e-3, -1.25e-2});
  check("gyro_scale_factor_error_ppm", {-1.22e4, -6.77e3, -7.55e3});
  check("gyro_misalignment_mrad", {0.53 * kDeg * 1e3, 0.018 * kDeg * 1e3, 0.29 * kDeg * 1e3,
                                   -0.60 * kDeg * 1e3, 0.32 * kDeg * 1e3, 0.84 * kDeg * 1e3});
  check("gyro_temperature_coefficient_dps_per_c", {0.002, -0.001, 0.0005});

  fsn::Mat3 S;
  S << 1.05, 0.03, -0.02, 0.03, 0.97, 0.04, -0.02, 0.04, 1.02;
  const Vec3 beta(12.0, -8.0, 5.0);
  {
    std::ofstream mag(dir / "mag" / "mag.csv");
    mag << "t_ns,mag_x_uT,mag_y_uT,mag_z_uT\n";
    mag.precision(10);
    std::uniform_real_distribution<double> u(-1, 1);
    std::normal_distribution<double> mn(0, 0.3);
    const fsn::Mat3 Sinv = S.inverse();
    for (int64_t k = 0; k < 3000; ++k) {
      const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
      const Vec3 m = Sinv * (48.0 * d + beta) + Vec3(mn(rng), mn(rng), mn(rng));
      mag << k * 20'000'000 << ',' << m.x() << ',' << m.y() << ',' << m.z() << '\n';
    }
  }
  Process m({kFusion, "calibrate", "mag", (dir / "mag").string(), "--out",
             (dir / "iron.yaml").string(), "--field-ut", "48"},
            (dir / "mag.log").string());
  st = m.wait(60s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << m.log();
  y = fusion::test::readFile(dir / "iron.yaml");
  check("iron_bias_uT", {12.0, -8.0, 5.0});
  check("iron_scale_factor_error_ppm", {5e4, -3e4, 2e4});
  check("iron_misalignment_mrad", {30, -20, 30, 40, -20, 40});
  fsys::remove_all(dir);
}

TEST(CalibrateCli, AManoeuvreThatMissesAnAxisIsRefusedAndWritesNothing) {
  const fsys::path dir = "/tmp/fusion-calib-bad-" + std::to_string(getpid());
  fsys::remove_all(dir);
  writeSixPositionLog(dir / "log", fsn::TriadCalibration(), {0, 1});  // z never up or down
  Process cal({kFusion, "calibrate", "accel", (dir / "log").string(), "--out",
               (dir / "calib.yaml").string()},
              (dir / "calibrate.log").string());
  const auto st = cal.wait(60s);
  ASSERT_TRUE(st && WIFEXITED(*st));
  EXPECT_NE(WEXITSTATUS(*st), 0);
  EXPECT_NE(cal.log().find("does not excite the z axis"), std::string::npos) << cal.log();
  EXPECT_FALSE(fsys::exists(dir / "calib.yaml"));
  fsys::remove_all(dir);
}

TEST(CalibrateCli, AllanOfAStaticLogGivesTheSimulatedNoiseWithinTenPercent) {
  const fsys::path dir = "/tmp/fusion-allan-" + std::to_string(getpid());
  fsys::remove_all(dir);
  fsys::create_directories(dir / "log");
  const double kDeg = M_PI / 180;
  fsn::AxisNoise::Config g, a;
  g.white_density = 0.005 * kDeg;
  g.instability_sigma = 0.002 * kDeg;
  g.instability_tau_s = 20;
  a.white_density = 0.0006;
  a.instability_sigma = 0.0002;
  a.instability_tau_s = 20;
  std::vector<fsn::AxisNoise> axes = {fsn::AxisNoise(g), fsn::AxisNoise(g), fsn::AxisNoise(g),
                                      fsn::AxisNoise(a), fsn::AxisNoise(a), fsn::AxisNoise(a)};
  std::mt19937_64 rng(8);
  {
    std::ofstream imu(dir / "log" / "imu.csv");
    imu << "t_ns,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
    imu.precision(10);
    for (long k = 0; k < 360000; ++k) {  // 1 h at 100 Hz
      imu << k * 10'000'000;
      for (int i = 0; i < 6; ++i)
        imu << ',' << axes[i].sample(0.01, rng) + (i == 5 ? -9.80665 : 0.0);
      imu << '\n';
    }
  }
  Process p({kFusion, "allan", (dir / "log").string(), "--out", (dir / "noise.yaml").string()},
            (dir / "allan.log").string());
  const auto st = p.wait(120s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << p.log();
  const std::string y = fusion::test::readFile(dir / "noise.yaml");
  auto value = [&](const std::string& key) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(y, m, std::regex(key + ": ([0-9.e+-]+)"))) << key << "\n" << y;
    return m.size() > 1 ? std::stod(m[1]) : NAN;
  };
  EXPECT_NEAR(value("gyro_noise_density_dps_rthz"), 0.005, 0.0005);
  EXPECT_NEAR(value("accel_noise_density_mps2_rthz"), 0.0006, 0.00006);
  EXPECT_NEAR(value("gyro_bias_instability_dps"), 0.002, 0.0002);
  EXPECT_NEAR(value("accel_bias_instability_mps2"), 0.0002, 0.00002);
  EXPECT_TRUE(fsys::exists(dir / "log" / "allan.csv"));
  EXPECT_GT(fsys::file_size(dir / "log" / "allan.png"), 10000u) << "the log-log plot";
  // The ins_filter reads the file as is (noise_file): the effective configuration shows it.
  std::ofstream(dir / "filter.yaml")
      << "vehicle: v\ncomponents:\n  f: {type: ins_filter, "
         "parameters: {noise_file: "
      << (dir / "noise.yaml").string() << "}}\nnodes:\n  n: {components: [f]}\n";
  Process check({kFusion, "check", (dir / "filter.yaml").string()}, (dir / "check.log").string());
  const auto cs = check.wait(30s);
  ASSERT_TRUE(cs && WIFEXITED(*cs) && WEXITSTATUS(*cs) == 0) << check.log();
  EXPECT_TRUE(
      std::regex_search(check.log(), std::regex(R"(gyro_noise_density_dps_rthz *= *0\.00(4|5))")))
      << check.log();
  std::printf("%s", p.log().c_str());
  fsys::remove_all(dir);
}
