// core/nav Alignment: the first attitude of the INS, at rest under engine-like vibration, and in
// motion on the GNSS course (tilt carried by the gyros from a still run, or from the GNSS
// acceleration), on synthetic IMU data with known answers. IMU clock 100 Hz plus 0.37 ms, the
// fixes at 4 Hz 3.1 ms off the IMU's samples.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fusion/nav/alignment.hpp"
#include "fusion/nav/rotation.hpp"

namespace fn = fusion::nav;
using fn::Quat;
using fn::Vec3;

namespace {

constexpr double kDeg = M_PI / 180;
const fn::wgs84::Geodetic kPos = fn::wgs84::fromDegrees(40.1, -105.15, 1600);
const double kG = fn::wgs84::normalGravity(kPos.lat_rad, kPos.h_m);

int64_t ns(double t) {
  return std::llround(t * 1e9);
}
double imuTime(int k) {
  return 0.00037 + 0.01 * k;
}

// Angle between two attitudes.
double angleDeg(const Quat& a, const Quat& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle() / kDeg;
}

// An ideal IMU sample at attitude q_nb, NED acceleration a_n, body rate w_b, with the Earth's
// rate and a gyro bias.
fn::InertialSample sample(const Quat& q_nb, const Vec3& a_n, const Vec3& w_b, const Vec3& bias) {
  const fn::Mat3 C_bn = q_nb.toRotationMatrix().transpose();
  return {w_b + bias + C_bn * fn::earthRateNed(kPos.lat_rad),
          C_bn * (a_n - fn::wgs84::gravityNed(kPos.lat_rad, kPos.h_m))};
}

fn::AlignmentConfig config(fn::HeadingSource h) {
  fn::AlignmentConfig c;
  c.heading_source = h;
  c.still_s = 10;
  return c;
}

}  // namespace

// A parked car with its engine running: per-sample rates of 0.05 rad/s and accelerations of
// 0.5 m/s^2 (far beyond a per-sample stillness test), zero mean. The block means see rest.
TEST(Alignment, AtRestUnderVibrationFromBlockMeans) {
  auto c = config(fn::HeadingSource::kGiven);
  c.given_heading_rad = 40 * kDeg;
  fn::Alignment a(c);
  a.setPosition(kPos);
  const Quat q = fn::quaternionFromEuler({40 * kDeg, -3 * kDeg, 2 * kDeg});
  const Vec3 bias(0.004, -0.002, 0.003);
  std::mt19937 rng(7);
  std::normal_distribution<double> nw(0, 0.05), nf(0, 0.5);
  int k = 0;
  for (; k < 3000 && !a.done(); ++k) {
    fn::InertialSample s = sample(q, Vec3::Zero(), Vec3::Zero(), bias);
    s.w_ib_b += Vec3(nw(rng), nw(rng), nw(rng));
    s.f_b += Vec3(nf(rng), nf(rng), nf(rng));
    a.addImu(ns(imuTime(k)), s);
  }
  ASSERT_TRUE(a.done()) << a.whyNot();
  const auto& r = a.result();
  EXPECT_NEAR(static_cast<double>(r.t_ns) * 1e-9, 10.0, 1.05);  // the first 10 s still run
  EXPECT_TRUE(r.at_imu_sample);
  EXPECT_LT(angleDeg(r.state.q_nb, q), 0.3);
  EXPECT_NEAR(fn::eulerFromQuaternion(r.state.q_nb).yaw, 40 * kDeg, 1e-9);
  EXPECT_LT((r.gyro_bias - bias).norm(), 0.006);  // 0.05 / sqrt(1000) per axis, and the Earth
  EXPECT_NEAR(r.state.v_n.norm(), 0, 1e-12);
}

// The vibration beyond the spread bounds: not still, and the reason names it.
TEST(Alignment, VibrationBeyondTheSpreadBoundIsNotStill) {
  auto c = config(fn::HeadingSource::kGiven);
  c.still_max_rate_spread_radps = 0.02;
  fn::Alignment a(c);
  a.setPosition(kPos);
  std::mt19937 rng(3);
  std::normal_distribution<double> nw(0, 0.05);
  for (int k = 0; k < 3000; ++k) {
    fn::InertialSample s = sample(Quat::Identity(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
    s.w_ib_b += Vec3(nw(rng), nw(rng), nw(rng));
    EXPECT_FALSE(a.addImu(ns(imuTime(k)), s));
  }
  EXPECT_FALSE(a.done());
  EXPECT_EQ(a.stillBlocks(), 0);
  EXPECT_NE(a.whyNot().find("by vibration"), std::string::npos) << a.whyNot();
}

// Constant velocity looks like rest to an IMU: the GNSS speed says otherwise. Once the car stops
// the still run starts, and aligns 10 s later.
TEST(Alignment, AGnssSpeedAboveTheBoundIsNotStill) {
  fn::Alignment a(config(fn::HeadingSource::kGiven));
  const Quat q = Quat::Identity();
  int k = 0;
  double next_fix = 0.0031;
  auto run = [&](double until, double speed) {
    for (; imuTime(k) < until && !a.done(); ++k) {
      a.addImu(ns(imuTime(k)), sample(q, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()));
      if (imuTime(k + 1) > next_fix) {
        a.addGnss(ns(next_fix), kPos, Vec3(speed, 0, 0), fn::Mat3::Identity() * 0.01);
        next_fix += 0.25;
      }
    }
  };
  run(30, 10.0);
  EXPECT_FALSE(a.done());
  EXPECT_EQ(a.stillBlocks(), 0);
  EXPECT_NE(a.whyNot().find("GNSS moving"), std::string::npos) << a.whyNot();
  run(60, 0.0);
  ASSERT_TRUE(a.done()) << a.whyNot();
  EXPECT_NEAR(static_cast<double>(a.result().t_ns) * 1e-9, 41.0, 1.05);
}

// gnss_course: still (tilted) for 5 s, then the car turns 90 deg in 3 s and rolls into the turn,
// then a fix at 2 m/s: the still run's tilt carried by the gyros gives the attitude of now, with
// the course as heading; position moved from the antenna to the IMU.
TEST(Alignment, OnTheCourseWithTheStillTiltCarriedByTheGyros) {
  auto c = config(fn::HeadingSource::kGnssCourse);
  c.lever_arm_b = Vec3(0.5, 0, -1.0);
  fn::Alignment a(c);
  const Vec3 bias(0.003, 0.001, -0.002);
  Quat q = fn::quaternionFromEuler({10 * kDeg, 2 * kDeg, -1.5 * kDeg});
  int k = 0;
  for (; imuTime(k) < 5; ++k)
    a.addImu(ns(imuTime(k)), sample(q, Vec3::Zero(), Vec3::Zero(), bias));
  const Vec3 w_b(0.02, -0.01, M_PI / 2 / 3);  // turning, with some roll and pitch rate
  for (; imuTime(k) < 8; ++k) {
    q = (q * fn::quaternionFromRotationVector(w_b * 0.01)).normalized();
    EXPECT_FALSE(a.addImu(ns(imuTime(k)), sample(q, Vec3::Zero(), w_b, bias)));
  }
  const double course = fn::eulerFromQuaternion(q).yaw;
  const Vec3 v(2 * std::cos(course), 2 * std::sin(course), 0);
  const fn::wgs84::Geodetic antenna = fn::wgs84::nedToGeodetic(q * c.lever_arm_b, kPos);
  ASSERT_TRUE(a.addGnss(ns(imuTime(k - 1) + 0.0031), antenna, v, fn::Mat3::Identity() * 0.0025));
  const auto& r = a.result();
  EXPECT_FALSE(r.at_imu_sample);
  EXPECT_LT(angleDeg(r.state.q_nb, q), 0.05) << r.how;
  EXPECT_LT(fn::wgs84::geodeticToNed(r.state.pos, kPos).norm(), 1e-3);
  EXPECT_NEAR(r.heading_sigma_rad, std::max(c.heading_sigma_rad, 0.05 / 2), 1e-9);
  EXPECT_LT((r.gyro_bias - bias).norm(), 1e-6);
  EXPECT_NE(r.how.find("carried by the gyros"), std::string::npos) << r.how;
}

// gnss_course without any still run (the filter starts while driving uphill, accelerating): the
// tilt from the mean specific force against the GNSS acceleration.
TEST(Alignment, OnTheCourseInMotionFromTheGnssAcceleration) {
  auto c = config(fn::HeadingSource::kGnssCourse);
  c.course_speed_mps = 3.0;
  fn::Alignment a(c);
  const Quat q = fn::quaternionFromEuler({60 * kDeg, 5 * kDeg, -2 * kDeg});
  const Vec3 fwd = q * Vec3::UnitX();
  const double acc = 1.0, v0 = 0.8;
  double next_fix = 0.0031;
  bool done = false;
  for (int k = 0; k < 1000 && !done; ++k) {
    const double t = imuTime(k);
    a.addImu(ns(t), sample(q, acc * fwd, Vec3::Zero(), Vec3::Zero()));
    if (imuTime(k + 1) > next_fix) {
      done =
          a.addGnss(ns(next_fix), kPos, (v0 + acc * next_fix) * fwd, fn::Mat3::Identity() * 0.0025);
      next_fix += 0.25;
    }
  }
  ASSERT_TRUE(done) << a.whyNot();
  const auto& r = a.result();
  EXPECT_EQ(a.stillBlocks(), 0);
  EXPECT_LT(angleDeg(r.state.q_nb, q), 0.05) << r.how;
  EXPECT_NE(r.how.find("in motion"), std::string::npos) << r.how;
  EXPECT_GT(r.tilt_sigma_rad, c.tilt_sigma_rad);  // as good as the GNSS acceleration
  EXPECT_LT((r.state.v_n - (v0 + acc * 2.2531) * fwd).norm(), 1e-9);
}

// Each source waits for what it needs, and says what.
TEST(Alignment, SaysWhatItWaitsFor) {
  fn::Alignment mag(config(fn::HeadingSource::kMagnetometer));
  for (int k = 0; k < 1200; ++k)
    mag.addImu(ns(imuTime(k)), sample(Quat::Identity(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()));
  EXPECT_FALSE(mag.done());
  EXPECT_NE(mag.whyNot().find("first GNSS fix"), std::string::npos) << mag.whyNot();
  mag.setPosition(kPos);
  for (int k = 1200; k < 2400; ++k)
    mag.addImu(ns(imuTime(k)), sample(Quat::Identity(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()));
  EXPECT_NE(mag.whyNot().find("magnetometer"), std::string::npos) << mag.whyNot();
  fn::Alignment course(config(fn::HeadingSource::kGnssCourse));
  course.addImu(0, sample(Quat::Identity(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()));
  course.addGnss(1, kPos, Vec3(0.3, 0, 0), fn::Mat3::Identity() * 0.01);
  EXPECT_NE(course.whyNot().find("course_speed_mps"), std::string::npos) << course.whyNot();
}

// Vibration that averages out only over a whole block (a rate of +3 rad/s for half a block, -3
// for the other half, within a raised spread bound): no partial block is still (its mean is at
// least 3/99 rad/s), every whole block is. The run aligns at the last sample of the block that
// completes alignment_s: the open block is judged whole there.
TEST(Alignment, AtRestWhenOnlyWholeBlocksAreStill) {
  auto c = config(fn::HeadingSource::kGiven);
  c.still_s = 2.5;
  c.still_max_rate_spread_radps = 5;
  fn::Alignment a(c);
  a.setPosition(kPos);
  Quat q = Quat::Identity();
  int k = 0;
  for (; k < 1000 && !a.done(); ++k) {
    const Vec3 w(0, 0, (k % 100) < 50 ? 3.0 : -3.0);
    q = (q * fn::quaternionFromRotationVector(w * 0.01)).normalized();
    a.addImu(ns(imuTime(k)), sample(q, Vec3::Zero(), w, Vec3::Zero()));
  }
  ASSERT_TRUE(a.done()) << a.whyNot();
  // Blocks of 100 samples from 0.00037 s: the third is whole at sample 299, 2.99037 s.
  EXPECT_EQ(a.result().t_ns, ns(imuTime(299)));
  EXPECT_EQ(k, 300);
}
