#include <gtest/gtest.h>

#include <random>

#include "fusion/nav/compass.hpp"
#include "fusion/nav/wgs84.hpp"

using namespace fusion::nav;

namespace {
// What the sensors see at rest at attitude e in a field of inclination I (magnetic NED).
struct Sample {
  Vec3 f_b, m_b;
};
Sample sense(const EulerZYX& e, double inclination, double field_uT = 48.0) {
  const Mat3 C_bn = Rx(e.roll) * Ry(e.pitch) * Rz(e.yaw);  // the seed's G_p = Rx Ry Rz G_r
  const Vec3 B_r = field_uT * Vec3(std::cos(inclination), 0, std::sin(inclination));
  return {C_bn * Vec3(0, 0, -9.80665), C_bn * B_r};
}
}  // namespace

TEST(Compass, RecoversAttitudeAtManyOrientations) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> yaw(-kPi, kPi), tilt(-1.2, 1.2), roll(-2.5, 2.5);
  for (int i = 0; i < 2000; ++i) {
    const EulerZYX e{yaw(rng), tilt(rng), roll(rng)};
    const double incl = 49.5 * kDegToRad;
    const Sample s = sense(e, incl);
    CompassSolution c;
    ASSERT_EQ(tiltCompensatedHeading(s.f_b, s.m_b, 0.0, c), Status::kOk);
    EXPECT_NEAR(wrapAngle(c.magnetic_heading_rad - e.yaw), 0, 1e-12);
    EXPECT_NEAR(c.tilt.pitch_rad, e.pitch, 1e-12);
    EXPECT_NEAR(wrapAngle(c.tilt.roll_rad - e.roll), 0, 1e-12);
    EXPECT_NEAR(c.inclination_rad, incl, 1e-12);
    EXPECT_NEAR(c.field_norm, 48.0, 1e-12);
  }
}

TEST(Compass, DeclinationGivesTrueHeading) {
  const Sample s = sense({170 * kDegToRad, 0.1, -0.2}, 1.0);
  CompassSolution c;
  ASSERT_EQ(tiltCompensatedHeading(s.f_b, s.m_b, 20 * kDegToRad, c), Status::kOk);
  EXPECT_NEAR(c.magnetic_heading_rad, 170 * kDegToRad, 1e-12);
  EXPECT_NEAR(c.heading_rad, -170 * kDegToRad, 1e-12);  // wrapped into [-pi, pi)
}

TEST(Compass, LevelNorthEastSouthWest) {
  for (double deg : {0.0, 90.0, -180.0, -90.0}) {
    const Sample s = sense({deg * kDegToRad, 0, 0}, 0.8);
    CompassSolution c;
    ASSERT_EQ(tiltCompensatedHeading(s.f_b, s.m_b, 0, c), Status::kOk);
    EXPECT_NEAR(wrapAngle(c.heading_rad - deg * kDegToRad), 0, 1e-12) << deg;
  }
}

TEST(Compass, IgnoringTiltWouldBeWrong) {
  // The reason for tilt compensation: with 30 deg of roll, the uncompensated heading is off.
  const EulerZYX e{60 * kDegToRad, 0, 30 * kDegToRad};
  const Sample s = sense(e, 60 * kDegToRad);
  CompassSolution c, naive;
  ASSERT_EQ(tiltCompensatedHeading(s.f_b, s.m_b, 0, c), Status::kOk);
  ASSERT_EQ(headingFromTilt(Tilt{0, 0}, s.m_b, 0, naive), Status::kOk);
  EXPECT_NEAR(c.heading_rad, e.yaw, 1e-12);
  EXPECT_GT(std::abs(naive.heading_rad - e.yaw), 10 * kDegToRad);
}

TEST(Compass, DegenerateAndBadInput) {
  CompassSolution c;
  EXPECT_EQ(tiltCompensatedHeading(Vec3(0, 0, 0), Vec3(20, 0, 40), 0, c), Status::kRankDeficient);
  EXPECT_EQ(tiltCompensatedHeading(Vec3(0, 0, -9.8), Vec3(0, 0, 40), 0, c),
            Status::kRankDeficient);  // field straight down: no horizontal direction
  EXPECT_EQ(tiltCompensatedHeading(Vec3(0, 0, -9.8), Vec3::Zero(), 0, c), Status::kRankDeficient);
  EXPECT_EQ(tiltCompensatedHeading(Vec3(NAN, 0, -9.8), Vec3(20, 0, 40), 0, c), Status::kNonFinite);
  EXPECT_EQ(tiltCompensatedHeading(Vec3(0, 0, -9.8), Vec3(20, INFINITY, 40), 0, c),
            Status::kNonFinite);
}
