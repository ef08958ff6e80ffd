#include <gtest/gtest.h>

#include <cmath>

#include "fusion/estimation/kalman.hpp"
#include "fusion/estimation/steady_state.hpp"

using namespace fusion::estimation;

TEST(Riccati, RandomWalkClosedForm) {
  // x+ = x + w (q), z = x + v (r): the a-priori steady P solves P^2 - q P - q r = 0.
  const double q = 0.3, r = 2.0;
  const auto s = solveDiscreteRiccati(MatX::Identity(1, 1), MatX::Identity(1, 1),
                                      MatX::Constant(1, 1, q), MatX::Constant(1, 1, r));
  ASSERT_EQ(s.status, Status::kOk);
  const double P = 0.5 * (q + std::sqrt(q * q + 4 * q * r));
  EXPECT_NEAR(s.P_prior(0, 0), P, 1e-12);
  EXPECT_NEAR(s.K(0, 0), P / (P + r), 1e-12);
  EXPECT_NEAR(s.P_post(0, 0), P * r / (P + r), 1e-12);
}

TEST(Riccati, MatchesTheConvergedFilterRecursion) {
  // A constant-velocity model: iterate the ordinary KF covariance and compare.
  const double dt = 0.1, q = 0.5, r = 0.25;
  MatX Phi(2, 2), Qd(2, 2), H(1, 2), R(1, 1);
  Phi << 1, dt, 0, 1;
  Qd << q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt;
  H << 1, 0;
  R << r;
  const auto s = solveDiscreteRiccati(Phi, H, Qd, R);
  ASSERT_EQ(s.status, Status::kOk);
  EXPECT_LT(s.residual, 1e-12);
  KalmanFilter<2> kf;
  kf.initialize(Vec<2>::Zero(), Mat<2, 2>::Identity() * 100);
  Mat<2, 2> P_prior;
  for (int k = 0; k < 5000; ++k) {
    kf.predict(Mat<2, 2>(Phi), Mat<2, 2>(Qd));
    P_prior = kf.P();
    kf.update<1>(Vec<1>(0.0), Mat<1, 2>(H), Mat<1, 1>(R));
  }
  EXPECT_LT((MatX(P_prior) - s.P_prior).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((MatX(kf.P()) - s.P_post).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT(s.iterations, 30);  // doubling converges quadratically
}

TEST(SteadyStateFilter, ConvergesToTheFullFilter) {
  const double dt = 0.1, q = 0.5, r = 0.25;
  MatX Phi(2, 2), Qd(2, 2), H(1, 2), R(1, 1);
  Phi << 1, dt, 0, 1;
  Qd << q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt;
  H << 1, 0;
  R << r;
  SteadyStateKalmanFilter ss;
  ss.configure(Phi, H, Qd, R);
  ASSERT_EQ(ss.initialize(VecX::Zero(2)), Status::kOk);
  KalmanFilter<2> kf;
  kf.initialize(Vec<2>::Zero(), Mat<2, 2>::Identity());
  double first = 0, last = 0;
  for (int k = 0; k < 500; ++k) {
    const double z = 1.0 + std::sin(0.05 * k);
    ss.predict();
    ss.update(VecX::Constant(1, z));
    kf.predict(Mat<2, 2>(Phi), Mat<2, 2>(Qd));
    kf.update<1>(Vec<1>(z), Mat<1, 2>(H), Mat<1, 1>(R));
    const double diff = (VecX(kf.x()) - ss.x()).norm();
    if (k == 0) first = diff;
    last = diff;
  }
  EXPECT_GT(first, 1e-3);  // sub-optimal during the transient...
  EXPECT_LT(last, 1e-9);   // ...identical once the full filter's gain has converged
}

TEST(SteadyStateFilter, UndetectableModelIsAConfigurationError) {
  // An unstable mode that is not observed has no steady state.
  MatX Phi(2, 2), H(1, 2);
  Phi << 1.1, 0, 0, 0.5;
  H << 0, 1;
  SteadyStateKalmanFilter ss;
  EXPECT_THROW(ss.configure(Phi, H, MatX::Identity(2, 2), MatX::Identity(1, 1)), ConfigError);
  EXPECT_EQ(ss.initialize(VecX::Zero(2)), Status::kNotInitialized);
}

TEST(Riccati, BadInput) {
  const MatX I = MatX::Identity(2, 2);
  EXPECT_EQ(solveDiscreteRiccati(I, MatX::Ones(1, 3), I, MatX::Ones(1, 1)).status,
            Status::kDimensionMismatch);
  EXPECT_EQ(solveDiscreteRiccati(I, MatX::Ones(1, 2), I, -MatX::Ones(1, 1)).status,
            Status::kNotPositiveDefinite);
  EXPECT_EQ(solveDiscreteRiccati(I, MatX::Ones(1, 2), -I, MatX::Ones(1, 1)).status,
            Status::kNotPositiveDefinite);
  MatX nan = I;
  nan(0, 0) = NAN;
  EXPECT_EQ(solveDiscreteRiccati(nan, MatX::Ones(1, 2), I, MatX::Ones(1, 1)).status,
            Status::kNonFinite);
}
