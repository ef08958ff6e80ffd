// Latency from an IMU sample to the fused state "now", ROS 2 path beside the native one, in one
// run (bench/ros2_hop.yaml, one process; the bench in another):
//   ROS 2   the bench writes sensor_msgs/Imu on /imu/data; imu (source ros2) -> nav_now ->
//           ros2_bridge; the bench receives the nav_msgs/Odometry of the sample's stamp;
//   native  the bench writes the same sample as fusion::msg::Imu (FRD) on r2/imu_native;
//           nav_now reads it straight; the bench receives the NavState of its stamp.
// The two writes of a sample alternate in order. Magnetometer and GNSS go as ROS 2 messages (the
// filters behind both nav_nows are the same). The samples come from a sensor-log folder (a run
// folder of tests/launch/ros2_reference.yaml), played at real time. Prints median, p90, p99 of
// each and their ratio. A harness that prints figures, not a test.
//
//   bench_ros2_hop LOG_FOLDER [--fusion PATH] [--launch FILE] [--domain D]
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace rt = fusion::runtime;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<std::vector<double>> readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');)
      r.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(r);
  }
  return rows;
}

geometry_msgs::msg::Vector3 v3(double x, double y, double z) {
  geometry_msgs::msg::Vector3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}

struct Latencies {
  std::mutex m;
  std::map<int64_t, Clock::time_point> written;
  std::vector<double> us;
  void received(int64_t stamp, Clock::time_point at) {
    std::lock_guard<std::mutex> lock(m);
    auto it = written.find(stamp);
    if (it != written.end())
      us.push_back(std::chrono::duration<double, std::micro>(at - it->second).count());
  }
  void wrote(int64_t stamp, Clock::time_point at) {
    std::lock_guard<std::mutex> lock(m);
    written[stamp] = at;
  }
  void print(const char* what, double* median, double* p99) {
    std::lock_guard<std::mutex> lock(m);
    std::sort(us.begin(), us.end());
    if (us.empty()) {
      std::printf("%-8s no samples\n", what);
      return;
    }
    *median = us[us.size() / 2];
    *p99 = us[us.size() * 99 / 100];
    std::printf("%-8s %6zu samples  median %7.1f us  p90 %7.1f us  p99 %7.1f us\n", what, us.size(),
                *median, us[us.size() * 9 / 10], *p99);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: bench_ros2_hop LOG_FOLDER [--fusion PATH] [--launch FILE] [--domain D]\n");
    return 2;
  }
  const std::string logs = argv[1];
  std::string fusion = "build/bin/fusion", launch = "bench/ros2_hop.yaml";
  int domain = 91;
  for (int k = 2; k + 1 < argc; k += 2) {
    const std::string a = argv[k];
    if (a == "--fusion") fusion = argv[k + 1];
    if (a == "--launch") launch = argv[k + 1];
    if (a == "--domain") domain = std::atoi(argv[k + 1]);
  }
  const auto imu = readCsv(logs + "/imu.csv"), mag = readCsv(logs + "/mag.csv"),
             gnss = readCsv(logs + "/gnss.csv");

  const std::string d = std::to_string(domain);
  setenv("FUSION_DOMAIN_ID", d.c_str(), 1);
  const pid_t vehicle = fork();
  if (vehicle == 0) {
    const int null = ::open("/dev/null", 1);
    dup2(null, 1);
    dup2(null, 2);
    execl(fusion.c_str(), fusion.c_str(), "launch", launch.c_str(), "--idle", "2", "--duration",
          "150", nullptr);
    _exit(127);
  }

  rt::Participant p(domain, rt::TransportConfig{}, "bench_ros2_hop");
  const rt::QosSettings ros_w = rt::ros2Qos(rt::Direction::kPublish);
  rt::QosSettings ros_r = ros_w;  // a reliable reader: ROS 2's default subscription
  auto w_imu = p.createWriter("rt/imu/data", rt::WireTraits<sensor_msgs::msg::Imu>::name, ros_w);
  auto w_mag =
      p.createWriter("rt/imu/mag", rt::WireTraits<sensor_msgs::msg::MagneticField>::name, ros_w);
  auto w_fix = p.createWriter("rt/fix", rt::WireTraits<sensor_msgs::msg::NavSatFix>::name, ros_w);
  auto w_vel =
      p.createWriter("rt/fix_velocity",
                     rt::WireTraits<geometry_msgs::msg::TwistWithCovarianceStamped>::name, ros_w);
  auto w_native = p.createWriter("r2/imu_native", rt::WireTraits<fusion::msg::Imu>::name,
                                 rt::defaultQos(rt::QosRole::kSensor));
  Latencies ros, native;
  auto r_odom =
      p.createReader("rt/r2/odometry/filtered", rt::WireTraits<nav_msgs::msg::Odometry>::name,
                     ros_r, [&](rt::SampleHandle s) {
                       const auto* o = static_cast<const nav_msgs::msg::Odometry*>(s.get());
                       ros.received(rt::rosStampNs(o->header().stamp()), Clock::now());
                     });
  auto r_nav = p.createReader("r2/now_native/nav", rt::WireTraits<fusion::msg::NavState>::name,
                              rt::defaultQos(rt::QosRole::kSensor), [&](rt::SampleHandle s) {
                                const auto* n = static_cast<const fusion::msg::NavState*>(s.get());
                                if (n->status() == 0)
                                  native.received(n->header().stamp_ns(), Clock::now());
                              });
  const auto t0 = Clock::now();
  while (w_imu->matchedReaders() == 0 || w_native->matchedReaders() == 0 ||
         w_fix->matchedReaders() == 0 || r_odom->matchedWriters() == 0 ||
         r_nav->matchedWriters() == 0) {
    if (Clock::now() - t0 > std::chrono::seconds(30)) {
      std::fprintf(stderr, "bench_ros2_hop: the vehicle did not come up in 30 s\n");
      kill(vehicle, SIGTERM);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));

  // Real time, every stream in time order; FRD -> FLU and NED -> ENU for the ROS 2 messages.
  std::size_t i = 0, m = 0, g = 0;
  const double first = imu.empty() ? 0 : imu[0][0];
  const auto play0 = Clock::now();
  auto stampOf = [](double ns) { return rt::rosTime(static_cast<int64_t>(ns)); };
  while (i < imu.size() || m < mag.size() || g < gnss.size()) {
    const double ti = i < imu.size() ? imu[i][0] : 1e300, tm = m < mag.size() ? mag[m][0] : 1e300,
                 tg = g < gnss.size() ? gnss[g][0] : 1e300;
    std::this_thread::sleep_until(
        play0 + std::chrono::nanoseconds(static_cast<int64_t>(std::min({ti, tm, tg}) - first)));
    if (ti <= tm && ti <= tg) {
      const auto& r = imu[i];
      sensor_msgs::msg::Imu s;
      s.header().stamp(stampOf(r[0]));
      s.header().frame_id("imu_link");
      s.orientation_covariance({-1, 0, 0, 0, 0, 0, 0, 0, 0});
      s.angular_velocity(v3(r[1], -r[2], -r[3]));
      s.angular_velocity_covariance({-1, 0, 0, 0, 0, 0, 0, 0, 0});
      s.linear_acceleration(v3(r[4], -r[5], -r[6]));
      fusion::msg::Imu n;
      n.header().stamp_ns(static_cast<int64_t>(r[0]));
      n.header().source("bench");
      n.header().frame_id("body");
      n.angular_rate_radps().x(r[1]);
      n.angular_rate_radps().y(r[2]);
      n.angular_rate_radps().z(r[3]);
      n.specific_force_mps2().x(r[4]);
      n.specific_force_mps2().y(r[5]);
      n.specific_force_mps2().z(r[6]);
      std::array<double, 9> c{};
      c[0] = c[4] = c[8] = 1e-6;
      n.angular_rate_covariance(c);
      n.specific_force_covariance(c);
      auto writeRos = [&] {
        ros.wrote(static_cast<int64_t>(r[0]), Clock::now());
        w_imu->write(&s);
      };
      auto writeNative = [&] {
        native.wrote(static_cast<int64_t>(r[0]), Clock::now());
        w_native->write(&n);
      };
      if (i % 2) {
        writeRos();
        writeNative();
      } else {
        writeNative();
        writeRos();
      }
      ++i;
    } else if (tm <= tg) {
      const auto& r = mag[m++];
      sensor_msgs::msg::MagneticField s;
      s.header().stamp(stampOf(r[0]));
      s.header().frame_id("imu_link");
      s.magnetic_field(v3(r[1] * 1e-6, -r[2] * 1e-6, -r[3] * 1e-6));
      w_mag->write(&s);
    } else {
      const auto& r = gnss[g++];
      geometry_msgs::msg::TwistWithCovarianceStamped v;
      v.header().stamp(stampOf(r[0]));
      v.header().frame_id("gps");
      v.twist().twist().linear(v3(r[5], r[4], -r[6]));
      std::array<double, 36> c{};
      c[0] = r[11] * r[11];
      c[7] = r[10] * r[10];
      c[14] = r[12] * r[12];
      v.twist().covariance(c);
      w_vel->write(&v);
      sensor_msgs::msg::NavSatFix f;
      f.header() = v.header();
      f.status().status(0);
      f.latitude(r[1]);
      f.longitude(r[2]);
      f.altitude(r[3]);
      f.position_covariance({r[8] * r[8], 0, 0, 0, r[7] * r[7], 0, 0, 0, r[9] * r[9]});
      f.position_covariance_type(2);
      w_fix->write(&f);
    }
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  w_imu.reset();
  w_mag.reset();
  w_fix.reset();
  w_vel.reset();
  w_native.reset();
  int st = 0;
  waitpid(vehicle, &st, 0);
  double rm = 0, rp = 0, nm = 0, np = 0;
  std::printf("IMU sample -> fused state now, one run, %zu IMU samples at real time\n", imu.size());
  ros.print("ROS 2", &rm, &rp);
  native.print("native", &nm, &np);
  if (nm > 0 && np > 0)
    std::printf("ROS 2 / native: median %.2f, p99 %.2f (vehicle exit %d)\n", rm / nm, rp / np,
                WIFEXITED(st) ? WEXITSTATUS(st) : -1);
  return 0;
}
