#include <gtest/gtest.h>

#include <random>

#include "fusion/nav/rotation.hpp"

using namespace fusion::nav;

namespace {
std::vector<EulerZYX> sampleAngles() {
  std::vector<EulerZYX> out;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> yaw(-kPi, kPi), pitch(-1.5, 1.5), roll(-kPi, kPi);
  for (int i = 0; i < 500; ++i)
    out.push_back({yaw(rng), pitch(rng), roll(rng)});
  return out;
}
}  // namespace

TEST(Rotation, ElementalMatricesAreTheSeedsFrameRotations) {
  // Rx(a) turns the coordinates of a fixed vector into a frame rotated by +a about x.
  const Vec3 v = Rz(kPi / 2) * Vec3(1, 0, 0);  // a frame turned 90 deg right (yaw)
  EXPECT_NEAR(v.x(), 0, 1e-15);
  EXPECT_NEAR(v.y(), -1, 1e-15);  // north now lies on the new frame's left (-y)
  for (double a : {0.3, -1.2, 2.9}) {
    EXPECT_TRUE((Rx(a) * Rx(-a)).isIdentity(1e-15));
    EXPECT_TRUE(Rx(-a).isApprox(Rx(a).transpose()));
    EXPECT_NEAR(Ry(a).determinant(), 1.0, 1e-15);
  }
}

TEST(Rotation, DcmIsTransposeOfSeedProduct) {
  for (const auto& e : sampleAngles()) {
    const Mat3 C_bn = Rx(e.roll) * Ry(e.pitch) * Rz(e.yaw);
    EXPECT_TRUE(dcmFromEuler(e).isApprox(C_bn.transpose(), 1e-14));
  }
}

TEST(Rotation, EulerDcmQuaternionRoundTrips) {
  for (const auto& e : sampleAngles()) {
    const Mat3 R = dcmFromEuler(e);
    const EulerZYX back = eulerFromDcm(R);
    EXPECT_NEAR(back.yaw, e.yaw, 1e-12);
    EXPECT_NEAR(back.pitch, e.pitch, 1e-12);
    EXPECT_NEAR(back.roll, e.roll, 1e-12);
    const Quat q = quaternionFromEuler(e);
    EXPECT_GE(q.w(), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_TRUE(dcmFromQuaternion(q).isApprox(R, 1e-13));
    EXPECT_TRUE(quaternionFromDcm(R).coeffs().isApprox(q.coeffs(), 1e-12));
    const EulerZYX fromq = eulerFromQuaternion(q);
    EXPECT_NEAR(wrapAngle(fromq.yaw - e.yaw), 0, 1e-12);
  }
}

TEST(Rotation, GimbalLockKeepsTheRotation) {
  const EulerZYX e{0.7, kPi / 2, 0.2};
  const Mat3 R = dcmFromEuler(e);
  const EulerZYX back = eulerFromDcm(R);
  EXPECT_EQ(back.roll, 0.0);
  EXPECT_TRUE(dcmFromEuler(back).isApprox(R, 1e-9));
}

TEST(Rotation, QuaternionRotatesBodyIntoNed) {
  // Yaw 90 deg: the body's forward axis points east.
  const Quat q = quaternionFromEuler({kPi / 2, 0, 0});
  const Vec3 v_n = q * Vec3(1, 0, 0);
  EXPECT_NEAR(v_n.x(), 0, 1e-15);
  EXPECT_NEAR(v_n.y(), 1, 1e-15);
}

TEST(Rotation, ExpLogRoundTrip) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 300; ++i) {
    Vec3 v(g(rng), g(rng), g(rng));
    if (v.norm() > 3.1) v *= 3.1 / v.norm();
    if (i % 10 == 0) v *= 1e-10;  // the small-angle branch
    const Vec3 back = rotationVectorFromQuaternion(quaternionFromRotationVector(v));
    EXPECT_LT((back - v).norm(), 1e-12 * std::max(1.0, v.norm()));
  }
}

TEST(Rotation, IntegrationIsExactForConstantRate) {
  // 1000 steps at a constant body rate equal one rotation by the total angle.
  const Vec3 w(0.3, -0.2, 0.5);
  Quat q = quaternionFromEuler({0.1, 0.2, 0.3});
  const Quat q0 = q;
  const double dt = 0.001;
  for (int i = 0; i < 1000; ++i)
    q = integrateQuaternion(q, w, dt);
  const Quat expected = q0 * quaternionFromRotationVector(w * 1.0);
  EXPECT_LT(std::abs(std::abs(q.dot(expected)) - 1.0), 1e-13);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
}

TEST(Rotation, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3 * kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-kPi), -kPi, 1e-15);
  EXPECT_NEAR(wrapAngle(kPi), -kPi, 1e-15);
  EXPECT_NEAR(wrapAngle(0.5 + 4 * kPi), 0.5, 1e-12);
  const Vec3 a(1, 2, 3), b(-4, 0.5, 2);
  EXPECT_TRUE((skew(a) * b).isApprox(a.cross(b)));
}
