// Scenario simulation: the trajectory's ideal IMU output, integrated by the strapdown
// mechanization, reproduces the true trajectory; sensor models against their inverse.
#include <gtest/gtest.h>

#include <cmath>

#include "fusion/estimation/status.hpp"
#include "fusion/nav/strapdown.hpp"
#include "fusion/sim/sensor_sim.hpp"

namespace fs = fusion::sim;
namespace fn = fusion::nav;
using fn::Vec3;

namespace {

fs::TrajectoryConfig groundDrive() {
  fs::TrajectoryConfig c;
  c.vehicle = fs::VehicleKind::kGround;
  c.start = fn::wgs84::fromDegrees(47.4, 8.5, 400.0);
  c.heading_rad = 0.3;
  auto seg = [](const char* type, double T, double a, double r_dps, double p_dps) {
    fs::Segment s;
    s.type = type;
    s.duration_s = T;
    s.accel_mps2 = a;
    s.turn_rate_radps = r_dps * fn::kDegToRad;
    s.pitch_rate_radps = p_dps * fn::kDegToRad;
    return s;
  };
  c.segments = {seg("stationary", 30, 0, 0, 0), seg("accelerate", 10, 1.5, 0, 0),
                seg("cruise", 40, 0, 0, 0),     seg("turn", 30, 0, 6, 0),
                seg("climb", 10, 0, 0, 0.5),    seg("cruise", 40, 0, 0, 0),
                seg("climb", 10, 0, 0, -0.5),   seg("turn", 30, 0.2, -8, 0),
                seg("cruise", 60, 0, 0, 0),     seg("accelerate", 10, -1.0, 0, 0),
                seg("cruise", 30, 0, 3, 0)};
  return c;  // 300 s
}

fs::TrajectoryConfig multicopterFlight() {
  fs::TrajectoryConfig c = groundDrive();
  c.vehicle = fs::VehicleKind::kMulticopter;
  return c;
}

struct Drift {
  double horizontal_m = 0, vertical_m = 0, velocity_mps = 0, attitude_rad = 0;
};

Drift integrate(const fs::TrajectoryConfig& cfg, double rate_hz) {
  fs::ImuSimConfig ic;
  ic.rate_hz = rate_hz;  // error-free
  fs::ImuSim imu(cfg, ic);
  fs::ImuSample s;
  fs::TruthState truth;
  EXPECT_TRUE(imu.next(s, &truth));
  fn::InsState ins{truth.pos, truth.v_n, truth.q_nb};
  fn::InertialSample prev{s.gyro_radps, s.accel_mps2};
  int64_t prev_t = s.t_ns;
  while (imu.next(s, &truth)) {
    const fn::InertialSample cur{s.gyro_radps, s.accel_mps2};
    fn::strapdownStep(ins, prev, cur, static_cast<double>(s.t_ns - prev_t) * 1e-9);
    prev = cur;
    prev_t = s.t_ns;
  }
  EXPECT_NEAR(static_cast<double>(prev_t), 300e9, 1e7);
  Drift d;
  const Vec3 e = fn::wgs84::geodeticToNed(ins.pos, truth.pos);
  d.horizontal_m = std::hypot(e.x(), e.y());
  d.vertical_m = std::abs(e.z());
  d.velocity_mps = (ins.v_n - truth.v_n).norm();
  d.attitude_rad = ins.q_nb.angularDistance(truth.q_nb);
  return d;
}

}  // namespace

TEST(Trajectory, StationaryStartMeasuresGravityAndEarthRate) {
  fs::Trajectory t(groundDrive());
  const fs::TruthState s = t.at(5'000'000'000);
  EXPECT_NEAR(s.v_n.norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.f_b.norm(), fn::wgs84::normalGravity(s.pos.lat_rad, s.pos.h_m), 1e-9);
  EXPECT_LT(s.f_b.z(), -9.7);  // specific force points up: -g in FRD
  EXPECT_NEAR(s.w_ib_b.norm(), fn::wgs84::kEarthRate_radps, 1e-12);
}

TEST(Trajectory, RejectsNegativeSpeedAndMovingStationarySegments) {
  auto c = groundDrive();
  c.segments[1].accel_mps2 = -1.0;  // brake from rest
  EXPECT_THROW(fs::Trajectory{c}, fusion::estimation::ConfigError);
  c = groundDrive();
  c.speed_mps = 3;
  try {
    fs::Trajectory t(c);
    FAIL() << "a moving stationary segment must be refused";
  } catch (const fusion::estimation::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("segments[0] (stationary)"), std::string::npos)
        << e.what();
  }
  c = groundDrive();
  c.segments[3].duration_s = 0;
  EXPECT_THROW(fs::Trajectory{c}, fusion::estimation::ConfigError);
}

TEST(Trajectory, VelocityIsTheDerivativeOfPosition) {
  fs::Trajectory t(groundDrive());
  for (double ts : {45.0, 95.0, 123.4, 205.0}) {
    const int64_t k = static_cast<int64_t>(ts * 1e9);
    const fs::TruthState a = t.at(k - 1'000'000), b = t.at(k + 1'000'000), m = t.at(k);
    const Vec3 d = fn::wgs84::geodeticToNed(b.pos, a.pos) / 2e-3;
    EXPECT_LT((d - m.v_n).norm(), 1e-5) << "t = " << ts;
    EXPECT_LT(((b.v_n - a.v_n) / 2e-3 - m.a_n).norm(), 1e-5) << "t = " << ts;
  }
}

// The bound: error-free IMU + strapdown reproduces the 300 s trajectory. Stated bounds
// (measured values printed; 2026-12-14: ground 100 Hz 0.66 mm, multicopter 200 Hz 2.3 m and
// 800 Hz 0.14 m): ground vehicle at 100 Hz horizontal < 1 cm, vertical < 1 cm; multicopter
// (banked turns, tilting accelerations) at 200 Hz < 3 m, at 800 Hz < 0.2 m. The drift is the
// mechanization's own integration error from point samples: it shrinks with the square of the
// IMU period (second-order scheme), which the tests check too.
TEST(Strapdown, ErrorFreeImuReproducesGroundTrajectoryOver300s) {
  const Drift d100 = integrate(groundDrive(), 100);
  const Drift d400 = integrate(groundDrive(), 400);
  std::printf(
      "ground 100 Hz: horizontal %.3g m vertical %.3g m velocity %.3g m/s attitude %.3g rad\n",
      d100.horizontal_m, d100.vertical_m, d100.velocity_mps, d100.attitude_rad);
  std::printf(
      "ground 400 Hz: horizontal %.3g m vertical %.3g m velocity %.3g m/s attitude %.3g rad\n",
      d400.horizontal_m, d400.vertical_m, d400.velocity_mps, d400.attitude_rad);
  EXPECT_LT(d100.horizontal_m, 0.01);
  EXPECT_LT(d100.vertical_m, 0.01);
  EXPECT_LT(d100.velocity_mps, 0.01);
  EXPECT_LT(d100.attitude_rad, 1e-5);
  EXPECT_LT(d400.horizontal_m, d100.horizontal_m / 4);  // converges as dt^2 (or better)
}

TEST(Strapdown, ErrorFreeImuReproducesMulticopterFlightOver300s) {
  const Drift d = integrate(multicopterFlight(), 200);
  const Drift d8 = integrate(multicopterFlight(), 800);
  std::printf("multicopter 800 Hz: horizontal %.3g m attitude %.3g rad\n", d8.horizontal_m,
              d8.attitude_rad);
  std::printf(
      "multicopter 200 Hz: horizontal %.3g m vertical %.3g m velocity %.3g m/s attitude %.3g rad\n",
      d.horizontal_m, d.vertical_m, d.velocity_mps, d.attitude_rad);
  EXPECT_LT(d.horizontal_m, 3.0);
  EXPECT_LT(d.vertical_m, 0.1);
  EXPECT_LT(d.attitude_rad, 3e-5);
  EXPECT_LT(d8.horizontal_m, 0.2);
  EXPECT_LT(d8.horizontal_m, d.horizontal_m / 10);
}

TEST(SensorSim, CalibrationUndoesTheErrorModelExactly) {
  fs::TriadModel m;
  m.errors.scale_factor_error = Vec3(0.01, -0.02, 0.005);
  m.errors.d_xy = 0.002;
  m.errors.d_zx = -0.003;
  m.errors.d_yz = 0.001;
  m.errors.bias = Vec3(0.1, -0.2, 0.05);
  m.temperature_coefficient = Vec3(0.001, 0.002, -0.003);
  fs::TriadSimulator sim(m);
  fusion::sensors::TriadCalibration cal(m.errors);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 100; ++k) {
    const Vec3 truth = Vec3::Random() * 5;
    const double temp = 10.0 + k * 0.3;
    const Vec3 raw = sim.apply(truth, temp, 0.01, rng, nullptr);
    Vec3 back = cal.calibrate(raw);
    for (int i = 0; i < 3; ++i)
      back[i] -= m.temperature_coefficient[i] * (temp - m.reference_temperature_c);
    EXPECT_LT((back - truth).norm(), 1e-12);
  }
}

TEST(SensorSim, GnssOutagesJumpsAndFreezesAsConfigured) {
  fs::GnssSimConfig g;
  g.rate_hz = 5;
  g.latency_s = 0.08;
  g.outages = {{100, 15}};
  g.jumps = {{150, 1, Vec3(20, 0, 0)}};
  g.freezes = {{200, 3}};
  fs::GnssSim sim(groundDrive(), g);
  fs::GnssSample s;
  fs::TruthState truth;
  int n = 0, in_outage = 0, jumps = 0, frozen = 0;
  while (sim.next(s, &truth)) {
    ++n;
    const double t = static_cast<double>(s.t_ns) * 1e-9;
    in_outage += t >= 100 && t < 115;
    EXPECT_EQ(s.available_ns - s.t_ns, 80'000'000);
    const Vec3 e = fn::wgs84::geodeticToNed(s.pos, truth.pos);
    if (s.fault == "jump") {
      ++jumps;
      EXPECT_NEAR(e.x(), 20, 6.0);
    }
    if (s.fault == "frozen") ++frozen;
  }
  EXPECT_EQ(in_outage, 0);
  EXPECT_EQ(n, 1501 - 75);
  EXPECT_EQ(jumps, 5);
  EXPECT_EQ(frozen, 15);
  EXPECT_EQ(sim.faults().size(), 3u);
}

TEST(SensorSim, MagnetometerStepsAndOutagesAndImuOutagesAsConfigured) {
  fs::MagSimConfig m;
  m.rate_hz = 10;
  m.steps = {{50, 10, Vec3(12, 0, 0)}};
  m.outages = {{100, 20}};
  fs::MagSimConfig clean = m;
  clean.steps.clear();
  clean.outages.clear();
  fs::MagSim a(groundDrive(), m), b(groundDrive(), clean);
  fs::MagSample sa, sb;
  int n = 0, stepped = 0;
  while (a.next(sa)) {
    ++n;
    while (b.next(sb) && sb.t_ns < sa.t_ns) {
    }
    ASSERT_EQ(sa.t_ns, sb.t_ns);
    const double t = static_cast<double>(sa.t_ns) * 1e-9;
    EXPECT_FALSE(t >= 100 && t < 120) << "a sample in the outage at " << t;
    const Vec3 d = sa.field_uT - sb.field_uT;  // the same noise: only the step differs
    if (t >= 50 && t < 60) {
      ++stepped;
      EXPECT_NEAR(d.x(), 12, 1e-9);
    } else {
      EXPECT_NEAR(d.norm(), 0, 1e-9);
    }
  }
  EXPECT_EQ(stepped, 100);
  EXPECT_EQ(n, 3001 - 200);
  ASSERT_EQ(a.faults().size(), 2u);
  fs::ImuSimConfig ic;
  ic.outages = {{10, 0.5}};
  fs::ImuSim imu(groundDrive(), ic);
  fs::ImuSample s;
  int64_t prev = -1, gap = 0;
  while (imu.next(s)) {
    if (prev >= 0) gap = std::max(gap, s.t_ns - prev);
    prev = s.t_ns;
  }
  EXPECT_EQ(gap, 510'000'000) << "0.5 s of 100 Hz samples missing";
  EXPECT_EQ(imu.faults().size(), 1u);
}

TEST(SensorSim, MagnetometerMeasuresTheFieldModelInBodyAxes) {
  fs::MagSimConfig m;
  m.intensity_uT = 48;
  m.inclination_rad = 64 * fn::kDegToRad;
  m.declination_rad = 2 * fn::kDegToRad;
  fs::MagSim sim(groundDrive(), m);
  fs::MagSample s;
  fs::TruthState truth;
  while (sim.next(s, &truth)) {
    EXPECT_NEAR(s.field_uT.norm(), 48, 1e-9);
    const Vec3 down(0, 0, 1);
    const Vec3 down_b = truth.q_nb.toRotationMatrix().transpose() * down;
    EXPECT_NEAR(std::asin(s.field_uT.dot(down_b) / 48), 64 * fn::kDegToRad, 1e-9);
  }
}
