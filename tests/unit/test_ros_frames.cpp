// The ROS conventions (REP-103/105) against the framework's: hand-worked cases (a heading, a
// roll and a pitch, a covariance, a velocity in base_link) and random round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fusion/nav/ros_frames.hpp"
#include "fusion/nav/rotation.hpp"

using namespace fusion::nav;
namespace ros = fusion::nav::ros;

namespace {
constexpr double kDeg = M_PI / 180;
Quat nedFrd(double roll_deg, double pitch_deg, double yaw_deg) {
  EulerZYX e;
  e.yaw = yaw_deg * kDeg;
  e.pitch = pitch_deg * kDeg;
  e.roll = roll_deg * kDeg;
  return quaternionFromEuler(e);
}
}  // namespace

TEST(RosFrames, AHeadingOf30DegreesNedIsAYawOf60DegreesEnu) {
  const Quat q = ros::enuFluFromNedFrd(nedFrd(0, 0, 30));
  const Vec3 forward = q * Vec3::UnitX();  // base_link x in ENU
  EXPECT_NEAR(std::atan2(forward.y(), forward.x()), 60 * kDeg, 1e-12);
  EXPECT_NEAR(forward.z(), 0, 1e-12);
  // 45 degrees (north-east) is 45 degrees both ways; up is up.
  const Quat q45 = ros::enuFluFromNedFrd(nedFrd(0, 0, 45));
  EXPECT_NEAR(std::atan2((q45 * Vec3::UnitX()).y(), (q45 * Vec3::UnitX()).x()), 45 * kDeg, 1e-12);
  EXPECT_NEAR((q45 * Vec3::UnitZ()).z(), 1, 1e-12);  // base_link z up
  // ENU yaw of a level vehicle: the quaternion about z by 45 degrees (x y z w).
  EXPECT_NEAR(std::abs(q45.z()), std::sin(22.5 * kDeg), 1e-12);
  EXPECT_NEAR(std::abs(q45.w()), std::cos(22.5 * kDeg), 1e-12);
}

TEST(RosFrames, ARollKeepsItsSignAPitchChangesItsSign) {
  // Right wing down by 10 degrees (FRD roll +10): FLU roll is +10 as well (left side up).
  const Mat3 R_roll = ros::enuFluFromNedFrd(nedFrd(10, 0, 90)).toRotationMatrix();
  // Heading east: base_link x is ENU x; its y (left) points north, tilted up by the roll.
  EXPECT_NEAR((R_roll * Vec3::UnitY()).z(), std::sin(10 * kDeg), 1e-12);
  // Nose up 10 degrees (FRD pitch +10): base_link x rises.
  const Mat3 R_pitch = ros::enuFluFromNedFrd(nedFrd(0, 10, 0)).toRotationMatrix();
  EXPECT_NEAR((R_pitch * Vec3::UnitX()).z(), std::sin(10 * kDeg), 1e-12);
  // As ROS roll-pitch-yaw (about FLU's own y, left): a nose-up pitch is negative.
  const EulerZYX e = eulerFromDcm(R_pitch);  // the same ZYX formula, now on ENU <- FLU
  EXPECT_NEAR(e.pitch, -10 * kDeg, 1e-12);
}

TEST(RosFrames, ACovarianceRotatesIntoEnuAndBack) {
  Mat3 P_ned = Vec3(1, 4, 9).asDiagonal();
  P_ned(0, 1) = P_ned(1, 0) = 0.5;
  const Mat3 P_enu = ros::rotateCovariance<3>(ros::enuFromNed(), P_ned);
  EXPECT_DOUBLE_EQ(P_enu(0, 0), 4);  // east
  EXPECT_DOUBLE_EQ(P_enu(1, 1), 1);  // north
  EXPECT_DOUBLE_EQ(P_enu(2, 2), 9);  // up
  EXPECT_DOUBLE_EQ(P_enu(0, 1), 0.5);
  EXPECT_TRUE(ros::rotateCovariance<3>(ros::enuFromNed(), P_enu).isApprox(P_ned, 1e-15));
  EXPECT_DOUBLE_EQ(ros::enuFromNed().determinant(), 1);  // proper rotations, both
  EXPECT_DOUBLE_EQ(ros::fluFromFrd().determinant(), 1);
}

TEST(RosFrames, OdometryAtTheOriginHeadingNorthAt10MetresPerSecond) {
  const wgs84::Geodetic o = wgs84::fromDegrees(47.4, 8.5, 500);
  const ros::LocalEnu plane(o);
  InsState s;
  s.pos = o;
  s.q_nb = nedFrd(0, 0, 0);
  s.v_n = Vec3(10, 0, 0);
  InsEkf::Cov P = InsEkf::Cov::Zero();
  P.block<3, 3>(0, 0) = Vec3(1, 4, 9).asDiagonal();  // N E D
  P.block<3, 3>(3, 3) = Vec3(0.01, 0.04, 0.09).asDiagonal();
  P.block<3, 3>(6, 6) = Vec3(1e-4, 2e-4, 3e-4).asDiagonal();  // psi N E D
  const ros::Odometry od = ros::toOdometry(plane, s, P, Vec3(0.1, 0.2, 0.3), Mat3::Identity());
  EXPECT_NEAR(od.position.norm(), 0, 1e-6);
  EXPECT_NEAR(od.pose_covariance(0, 0), 4, 1e-9);                   // east
  EXPECT_NEAR(od.pose_covariance(1, 1), 1, 1e-9);                   // north
  EXPECT_NEAR(od.pose_covariance(2, 2), 9, 1e-9);                   // up
  EXPECT_NEAR(od.pose_covariance(3, 3), 2e-4, 1e-15);               // about east
  EXPECT_NEAR(od.pose_covariance(5, 5), 3e-4, 1e-15);               // about up
  EXPECT_TRUE(od.linear_velocity.isApprox(Vec3(10, 0, 0), 1e-12));  // forward
  // Lateral velocity (base_link y): 0.04 from the east velocity error, plus the heading error
  // times the speed: (10 m/s)^2 * 3e-4.
  EXPECT_NEAR(od.twist_covariance(1, 1), 0.04 + 100 * 3e-4, 1e-12);
  EXPECT_NEAR(od.twist_covariance(2, 2), 0.09 + 100 * 2e-4, 1e-12);  // up: pitch error
  EXPECT_TRUE(od.angular_velocity.isApprox(Vec3(0.1, -0.2, -0.3), 1e-15));
  // 1 km north of the origin: y = 1000 m, on the ellipsoid's plane (z drops by ~ d^2 / 2R).
  InsState n = s;
  n.pos = wgs84::nedToGeodetic(Vec3(1000, 0, 0), o);
  const ros::Odometry on = ros::toOdometry(plane, n, P, Vec3::Zero(), Mat3::Identity());
  EXPECT_NEAR(on.position.y(), 1000, 1e-6);
  EXPECT_NEAR(on.position.x(), 0, 1e-6);
}

TEST(RosFrames, RandomRoundTripsAndCovariancesStayPositiveSemiDefinite) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 1000; ++k) {
    const Quat q = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Quat back = ros::nedFrdFromEnuFlu(ros::enuFluFromNedFrd(q));
    EXPECT_LT(std::abs(std::abs(back.dot(q)) - 1), 1e-12);
    Eigen::Matrix<double, 6, 6> A;
    for (int i = 0; i < 36; ++i)
      A(i / 6, i % 6) = u(rng);
    const Eigen::Matrix<double, 6, 6> P = A * A.transpose();
    Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Zero();
    T.block<3, 3>(0, 0) = ros::enuFromNed();
    T.block<3, 3>(3, 3) = q.toRotationMatrix();
    const Eigen::Matrix<double, 6, 6> Q = ros::rotateCovariance<6>(T, P);
    EXPECT_EQ(Q, Q.transpose());
    using Solver = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>;
    EXPECT_GT(Solver(Q).eigenvalues().minCoeff(), -1e-12);
    EXPECT_TRUE(ros::rotateCovariance<6>(T.transpose(), Q).isApprox(P, 1e-12));
  }
}
