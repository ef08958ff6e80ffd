// nav::estimateGnssTiming on a synthetic drive with known lags: fixes and IMU on their own clocks
// (stamps off any common grid, with jitter), the IMU mounted tilted and upside down, a gyro bias,
// noise; and recordings that cannot determine a lag, refused with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "fusion/nav/gnss_timing.hpp"

using fusion::nav::estimateGnssTiming;
using fusion::nav::GnssTimingResult;
using fusion::nav::TimingFix;
using fusion::nav::TimingImuSample;
using fusion::nav::Vec3;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180;

struct Drive {
  double turn = 1;   // scales the course's variation (0: straight)
  double speed = 8;  // mean speed, m/s
  double course(double t) const {
    return turn * (0.9 * std::sin(0.21 * t) + 0.5 * std::sin(0.57 * t + 1));
  }
  double rate(double t) const {
    return turn * (0.9 * 0.21 * std::cos(0.21 * t) + 0.5 * 0.57 * std::cos(0.57 * t + 1));
  }
  double v(double t) const { return speed > 0 ? speed + 2 * std::sin(0.1 * t) : 0; }
  double dv(double t) const { return speed > 0 ? 0.2 * std::cos(0.1 * t) : 0; }
};

struct Recording {
  std::vector<TimingImuSample> imu;
  std::vector<TimingFix> fixes;
};

// Truth integrated at 1 ms; fixes at 4 Hz (stamps 3.1 ms off the second, 2 ms jitter), their
// positions at the stamp, their velocity `velocity_lag` older; IMU at 100 Hz (0.37 ms off, 0.5 ms
// jitter), a sample stamped s showing the motion at s - imu_offset.
Recording record(const Drive& d, double duration_s, double velocity_lag, double imu_offset,
                 double gyro_bias, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  const double step = 1e-3;
  const int n = static_cast<int>(duration_s / step) + 2000;
  std::vector<Vec3> p(static_cast<std::size_t>(n));
  p[0] = Vec3::Zero();
  for (int i = 1; i < n; ++i) {
    const double t = (i - 0.5) * step - 1.0;  // truth from t = -1 s
    p[static_cast<std::size_t>(i)] =
        p[static_cast<std::size_t>(i - 1)] +
        step * d.v(t) * Vec3(std::cos(d.course(t)), std::sin(d.course(t)), 0);
  }
  const auto posAt = [&](double t) {
    const double x = (t + 1.0) / step;
    const int i = static_cast<int>(std::floor(x));
    const double w = x - i;
    return Vec3((1 - w) * p[static_cast<std::size_t>(i)] + w * p[static_cast<std::size_t>(i + 1)]);
  };
  const auto velAt = [&](double t) {
    return Vec3(d.v(t) * std::cos(d.course(t)), d.v(t) * std::sin(d.course(t)), 0);
  };
  Recording r;
  for (double k = 0; k * 0.25 < duration_s; ++k) {
    const double t = k * 0.25 + 0.0031 + 0.002 * (n01(rng) > 0 ? 1 : -1) * 0.5;
    TimingFix f;
    f.t_ns = static_cast<int64_t>(std::llround(t * 1e9)) + 1'700'000'000'000'000'000;
    f.p_ned_m = posAt(t) + 0.01 * Vec3(n01(rng), n01(rng), n01(rng));
    f.v_ned_mps = velAt(t - velocity_lag) + 0.02 * Vec3(n01(rng), n01(rng), n01(rng));
    r.fixes.push_back(f);
  }
  // sensor frame: v_b = R_bs v_s with roll 180, pitch 6.8, yaw 5 deg
  const Eigen::Matrix3d R_bs =
      (Eigen::AngleAxisd(5 * kDeg, Vec3::UnitZ()) * Eigen::AngleAxisd(6.8 * kDeg, Vec3::UnitY()) *
       Eigen::AngleAxisd(180 * kDeg, Vec3::UnitX()))
          .toRotationMatrix();
  for (double k = 0; k * 0.01 < duration_s; ++k) {
    const double s =
        k * 0.01 + 0.00037 + 0.0005 * std::uniform_real_distribution<double>(-1, 1)(rng);
    const double t = s - imu_offset;
    const Vec3 w_b(0, 0, d.rate(t));
    const Vec3 f_b(d.dv(t), d.v(t) * d.rate(t), -9.81);
    TimingImuSample m;
    m.t_ns = static_cast<int64_t>(std::llround(s * 1e9)) + 1'700'000'000'000'000'000;
    m.w_ib_b = R_bs.transpose() * w_b + Vec3(0.001, -0.002, 0) +
               R_bs.transpose() * Vec3(0, 0, gyro_bias) +
               0.002 * Vec3(n01(rng), n01(rng), n01(rng));
    m.f_b = R_bs.transpose() * f_b + 0.05 * Vec3(n01(rng), n01(rng), n01(rng));
    r.imu.push_back(m);
  }
  return r;
}

}  // namespace

TEST(GnssTiming, RecoversAVelocityLagAndAnImuOffsetOnTheirOwnClocks) {
  for (const auto& [lag, offset] : {std::pair{0.125, 0.08}, {0.0, -0.05}, {0.04, 0.0}}) {
    const Recording r = record(Drive{}, 300, lag, offset, 0.003, 7);
    const GnssTimingResult t = estimateGnssTiming(r.imu, r.fixes);
    std::printf(
        "lag %.3f -> %.4f (rms %.4f -> %.4f, n %d); offset %.3f -> %.4f (n %d); bias %.5f scale "
        "%.4f\n",
        lag, t.velocity_lag.lag_s, t.velocity_lag.rms_at_zero, t.velocity_lag.rms_at_lag,
        t.velocity_lag.samples, offset, t.imu_offset.lag_s, t.imu_offset.samples,
        t.gyro_vertical_bias_radps, t.gyro_vertical_scale);
    ASSERT_TRUE(t.velocity_lag.valid) << t.velocity_lag.why;
    ASSERT_TRUE(t.imu_offset.valid) << t.imu_offset.why;
    EXPECT_NEAR(t.velocity_lag.lag_s, lag, 0.004) << "lag " << lag;
    EXPECT_NEAR(t.imu_offset.lag_s, offset, 0.005) << "offset " << offset;
    // in the rate about down (the sensor is upside down: the fit finds the vertical itself)
    EXPECT_NEAR(t.gyro_vertical_bias_radps, 0.003, 2e-4);
    EXPECT_NEAR(t.gyro_vertical_scale, 1.0, 0.005);
    EXPECT_LT(t.velocity_lag.rms_at_lag, t.velocity_lag.rms_at_zero + 1e-12);
    EXPECT_GT(t.velocity_lag.samples, 1000);
    if (lag > 0.05) {
      EXPECT_LT(t.velocity_lag.rms_at_lag, 0.5 * t.velocity_lag.rms_at_zero);
    }
  }
}

TEST(GnssTiming, AStraightDriveCannotTimeTheImu) {
  Drive straight;
  straight.turn = 0;
  const Recording r = record(straight, 120, 0.1, 0.05, 0.003, 3);
  const GnssTimingResult t = estimateGnssTiming(r.imu, r.fixes);
  EXPECT_FALSE(t.imu_offset.valid);
  EXPECT_NE(t.imu_offset.why.find("hardly turns"), std::string::npos) << t.imu_offset.why;
}

TEST(GnssTiming, AVehicleAtRestDeterminesNeither) {
  Drive still;
  still.speed = 0;
  const Recording r = record(still, 60, 0.1, 0.05, 0.003, 5);
  const GnssTimingResult t = estimateGnssTiming(r.imu, r.fixes);
  EXPECT_FALSE(t.velocity_lag.valid);
  EXPECT_FALSE(t.imu_offset.valid);
  EXPECT_NE(t.velocity_lag.why.find("position differences"), std::string::npos)
      << t.velocity_lag.why;
  EXPECT_NE(t.imu_offset.why.find("course changes"), std::string::npos) << t.imu_offset.why;
}

TEST(GnssTiming, ALagBeyondTheSearchIsNotReportedAsFound) {
  const Recording r = record(Drive{}, 200, 0.6, 0.0, 0.0, 9);
  const GnssTimingResult t = estimateGnssTiming(r.imu, r.fixes);  // searches +-0.4 s
  EXPECT_FALSE(t.velocity_lag.valid);
  EXPECT_NE(t.velocity_lag.why.find("edge"), std::string::npos) << t.velocity_lag.why;
}
