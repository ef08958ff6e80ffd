#include <cmath>
#include <cstdio>

#include "fusion/estimation/estimate_fusion.hpp"
#include "fusion/estimation/kalman.hpp"
#include "fusion/nav/compass.hpp"
#include "fusion/nav/ins_ekf.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "fusion/sensorlog/csv.hpp"
#include "fusion/sensors/error_model.hpp"
#include "fusion/sim/trajectory.hpp"
#include "fusion/time/interpolate.hpp"

int main() {
  using namespace fusion;
  const auto f = estimation::fuseTwo(10.0, 4.0, 12.0, 1.0);
  estimation::KalmanFilter<2> kf;  // header-only template, instantiated here
  kf.initialize(estimation::Vec<2>::Zero(), estimation::Mat<2, 2>::Identity());
  kf.update<1>(estimation::Vec<1>(1.0), estimation::Mat<1, 2>(1, 0), estimation::Mat<1, 1>(1.0));
  nav::CompassSolution c;
  const auto s = nav::tiltCompensatedHeading(nav::Vec3(0, 0, -9.8), nav::Vec3(20, 0, 40), 0, c);
  // The runtime and the wire types link (Fast DDS, yaml-cpp through find_dependency), and the
  // launch loader runs: with no component linked in, it refuses the type with a clear message.
  fusion::msg::Imu imu;
  imu.header().stamp_ns(42);
  std::string refused;
  try {
    fusion::runtime::loadLaunchString(
        "vehicle: car\ncomponents: {t: {type: example_ticker}}\nnodes: {n: {components: [t]}}\n",
        "consumer.yaml");
  } catch (const fusion::runtime::LaunchError& e) {
    refused = e.what();
  }
  // The simulation and the INS EKF from the install.
  fusion::sim::TrajectoryConfig tc;
  tc.start = nav::wgs84::fromDegrees(45, 7, 100);
  tc.segments.push_back(fusion::sim::Segment{"stationary", 2.0});
  fusion::sim::Trajectory traj(tc);
  const auto truth = traj.at(1'000'000'000);
  nav::InsEkf ins(nav::InsEkfConfig{});
  ins.initialize({truth.pos, truth.v_n, truth.q_nb}, nav::Vec3::Zero(), nav::Vec3::Zero());
  const bool ins_ok = ins.predict({truth.w_ib_b, truth.f_b}, {truth.w_ib_b, truth.f_b}, 0.01) ==
                          estimation::Status::kOk &&
                      ins.state().v_n.norm() < 1e-6;
  const auto mid =
      fusion::time::interpolateLinear(0, nav::Vec3(0, 0, 0), 10, nav::Vec3(10, 0, 0), 5);
  std::printf("fused %.3f, kf %.3f, heading %.3f, imu stamp %lld, %s\n", f.estimate.value,
              kf.x()(0), c.heading_rad, static_cast<long long>(imu.header().stamp_ns()),
              refused.c_str());
  const bool ok = std::abs(f.estimate.value - 11.6) < 1e-12 && std::abs(kf.x()(0) - 0.5) < 1e-12 &&
                  s == estimation::Status::kOk && std::abs(c.heading_rad) < 1e-12 &&
                  refused.find("no component types linked in") != std::string::npos && mid &&
                  std::abs(mid->x() - 5.0) < 1e-12 &&
                  fusion::sensorlog::formatDouble(0.1) == "0.1" &&
                  fusion::sensors::TriadCalibration().S().isIdentity() && ins_ok;
  return ok ? 0 : 1;
}
