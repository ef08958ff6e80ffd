#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fusion/estimation/consistency.hpp"
#include "fusion/estimation/kalman.hpp"

using namespace fusion::estimation;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Constant-velocity model, state (position, velocity).
Mat<2, 2> cvPhi(double dt) {
  return (Mat<2, 2>() << 1, dt, 0, 1).finished();
}
Mat<2, 2> cvQ(double dt, double q) {
  return (Mat<2, 2>() << q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt).finished();
}
}  // namespace

TEST(KalmanFilter, ScalarUpdateMatchesClosedForm) {
  // GIVEN prior x = 1, P = 4 and measurement z = 3 with R = 1
  KalmanFilter<1> kf;
  ASSERT_EQ(kf.initialize(Vec<1>(1.0), Mat<1, 1>(4.0)), Status::kOk);
  UpdateReport<1> rep;
  // WHEN updated
  ASSERT_EQ(kf.update<1>(Vec<1>(3.0), Mat<1, 1>(1.0), Mat<1, 1>(1.0), &rep), Status::kOk);
  // THEN K = 4/5, x = 1 + 0.8 * 2, P = (1 - K) 4, and the same as inverse-variance fusion
  EXPECT_NEAR(kf.x()(0), 2.6, 1e-15);
  EXPECT_NEAR(kf.P()(0, 0), 0.8, 1e-15);
  EXPECT_NEAR(rep.nis, 4.0 / 5.0, 1e-15);
  EXPECT_TRUE(rep.accepted);
}

TEST(KalmanFilter, PredictWithControlAndProcessNoiseFactors) {
  KalmanFilter<2> kf;
  kf.initialize(Vec<2>(0, 1), Mat<2, 2>::Identity());
  const Mat<2, 1> Lambda(0.5, 1.0);
  const Vec<1> u(2.0);
  const Mat<2, 1> Gamma(0.5, 1.0);
  const Mat<1, 1> Q(0.1);
  ASSERT_EQ((kf.predict<1, 1>(cvPhi(1.0), Lambda, u, Gamma, Q)), Status::kOk);
  EXPECT_NEAR(kf.x()(0), 1.0 + 1.0, 1e-15);
  EXPECT_NEAR(kf.x()(1), 1.0 + 2.0, 1e-15);
  const Mat<2, 2> expected =
      cvPhi(1) * Mat<2, 2>::Identity() * cvPhi(1).transpose() + Gamma * Q * Gamma.transpose();
  EXPECT_LT((kf.P() - expected).norm(), 1e-15);
}

TEST(KalmanFilter, JosephFormStaysSymmetricPositiveDefinite) {
  // Very precise measurements on a large prior: the short form (I - KH)P loses symmetry and
  // definiteness in rounding; the Joseph form must not.
  KalmanFilter<2> kf;
  kf.initialize(Vec<2>::Zero(), (Mat<2, 2>() << 1e8, 0, 0, 1e8).finished());
  const Mat<1, 2> H(1.0, 1e-4);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(kf.predict(cvPhi(0.01), cvQ(0.01, 1e-6)), Status::kOk);
    ASSERT_EQ(kf.update<1>(Vec<1>(0.0), H, Mat<1, 1>(1e-12)), Status::kOk);
    ASSERT_TRUE(kf.P().isApprox(kf.P().transpose(), 0.0));
    ASSERT_EQ(checkCovariance(kf.P()), Status::kOk) << "step " << i;
  }
}

TEST(KalmanFilter, GateRejectsOutlierAndKeepsState) {
  KalmanFilter<1> kf;
  kf.initialize(Vec<1>(0.0), Mat<1, 1>(1.0));
  const double gate = chiSquareQuantile(0.999, 1);
  UpdateReport<1> rep;
  EXPECT_EQ(kf.update<1>(Vec<1>(100.0), Mat<1, 1>(1.0), Mat<1, 1>(1.0), &rep, gate),
            Status::kRejectedByGate);
  EXPECT_FALSE(rep.accepted);
  EXPECT_NEAR(rep.nis, 100.0 * 100.0 / 2.0, 1e-9);
  EXPECT_EQ(kf.x()(0), 0.0);
  EXPECT_EQ(kf.P()(0, 0), 1.0);
  EXPECT_EQ(kf.update<1>(Vec<1>(1.0), Mat<1, 1>(1.0), Mat<1, 1>(1.0), &rep, gate), Status::kOk);
}

TEST(KalmanFilter, BadInputIsRejectedWithoutSideEffects) {
  KalmanFilter<2> kf;
  EXPECT_EQ(kf.predict(cvPhi(1), cvQ(1, 1)), Status::kNotInitialized);
  EXPECT_EQ(kf.initialize(Vec<2>(kNaN, 0), Mat<2, 2>::Identity()), Status::kNonFinite);
  EXPECT_EQ(kf.initialize(Vec<2>::Zero(), -Mat<2, 2>::Identity()), Status::kNotPositiveDefinite);
  EXPECT_EQ(kf.initialize(Vec<2>::Zero(), (Mat<2, 2>() << 1, 0.5, 0, 1).finished()),
            Status::kNotPositiveDefinite);
  ASSERT_EQ(kf.initialize(Vec<2>(1, 2), Mat<2, 2>::Identity()), Status::kOk);
  const auto x = kf.x();
  const auto P = kf.P();
  Mat<2, 2> Phi_nan = cvPhi(1);
  Phi_nan(0, 1) = kNaN;
  EXPECT_EQ(kf.predict(Phi_nan, cvQ(1, 1)), Status::kNonFinite);
  Mat<2, 2> Q_inf = cvQ(1, 1);
  Q_inf(1, 1) = INFINITY;
  EXPECT_EQ(kf.predict(cvPhi(1), Q_inf), Status::kNonFinite);
  Mat<2, 2> Phi_infs = cvPhi(1);  // +inf and -inf together: caught although they could cancel
  Phi_infs(0, 0) = INFINITY;
  Phi_infs(1, 1) = -INFINITY;
  EXPECT_EQ(kf.predict(Phi_infs, cvQ(1, 1)), Status::kNonFinite);
  EXPECT_EQ(kf.update<1>(Vec<1>(kNaN), Mat<1, 2>(1, 0), Mat<1, 1>(1)), Status::kNonFinite);
  EXPECT_EQ(kf.update<1>(Vec<1>(1), Mat<1, 2>(1, 0), Mat<1, 1>(-1)), Status::kNotPositiveDefinite);
  EXPECT_EQ(kf.update<1>(Vec<1>(1), Mat<1, 2>(1, 0), Mat<1, 1>(0.0)), Status::kNotPositiveDefinite);
  EXPECT_EQ(
      kf.update<2>(Vec<2>(1, 1), Mat<2, 2>::Identity(), (Mat<2, 2>() << 1, 0.9, 0.1, 1).finished()),
      Status::kNotPositiveDefinite);  // asymmetric R
  EXPECT_EQ(kf.x(), x);
  EXPECT_EQ(kf.P(), P);
}

TEST(KalmanFilter, DynamicSizesCheckDimensions) {
  KalmanFilter<Eigen::Dynamic> kf;
  ASSERT_EQ(kf.initialize(VecX::Zero(3), MatX::Identity(3, 3)), Status::kOk);
  EXPECT_EQ(kf.predict(MatX::Identity(2, 2), MatX::Identity(2, 2)), Status::kDimensionMismatch);
  EXPECT_EQ(kf.update<Eigen::Dynamic>(VecX::Ones(2), MatX::Ones(2, 4), MatX::Identity(2, 2)),
            Status::kDimensionMismatch);
  EXPECT_EQ(kf.update<Eigen::Dynamic>(VecX::Ones(2), MatX::Ones(2, 3), MatX::Identity(3, 3)),
            Status::kDimensionMismatch);
  EXPECT_EQ(kf.initialize(VecX::Zero(3), MatX::Identity(2, 2)), Status::kDimensionMismatch);
  EXPECT_EQ(kf.update<Eigen::Dynamic>(VecX::Ones(2), MatX::Ones(2, 3), MatX::Identity(2, 2)),
            Status::kOk);
}

TEST(KalmanFilter, MonteCarloNeesWithinChiSquareBounds) {
  // GIVEN a constant-velocity target with position measurements, simulated from the filter's
  // own model over many seeds
  const double dt = 0.1, q = 0.5, r = 0.25;
  const int runs = 100, steps = 60;
  const auto Phi = cvPhi(dt);
  const auto Qd = cvQ(dt, q);
  const Eigen::LLT<Mat<2, 2>> Lq(Qd);
  const Mat<2, 2> P0 = Mat<2, 2>::Identity();
  std::vector<double> mean_nees(steps, 0.0);
  std::mt19937_64 rng(20261214);
  std::normal_distribution<double> g(0, 1);
  for (int run = 0; run < runs; ++run) {
    Vec<2> truth(g(rng), g(rng));  // drawn from the prior N(0, I)
    KalmanFilter<2> kf;
    kf.initialize(Vec<2>::Zero(), P0);
    for (int k = 0; k < steps; ++k) {
      truth = Phi * truth + Lq.matrixL() * Vec<2>(g(rng), g(rng));
      kf.predict(Phi, Qd);
      const Vec<1> z(truth(0) + std::sqrt(r) * g(rng));
      ASSERT_EQ(kf.update<1>(z, Mat<1, 2>(1, 0), Mat<1, 1>(r)), Status::kOk);
      double e = 0;
      ASSERT_EQ(nees(kf.x(), truth, kf.P(), e), Status::kOk);
      mean_nees[k] += e / runs;
    }
  }
  // THEN the run-averaged NEES lies inside its 95 % bounds at (nearly) every step, and its
  // average over time is close to the state dimension.
  const ChiSquareBounds b = averageChiSquareBounds(2, runs, 0.95);
  int inside = 0;
  double grand = 0;
  for (double m : mean_nees) {
    inside += (m >= b.lower && m <= b.upper);
    grand += m / steps;
  }
  EXPECT_GE(inside, static_cast<int>(0.9 * steps)) << "bounds " << b.lower << ".." << b.upper;
  EXPECT_GT(grand, b.lower);
  EXPECT_LT(grand, b.upper);
}

TEST(KalmanFilter, MisTunedFilterFailsTheNeesTest) {
  // The same test must catch a filter that believes its measurements are 100x better than they
  // are: otherwise the consistency check could not fail.
  const double dt = 0.1, q = 0.5, r = 0.25;
  const int runs = 100, steps = 60;
  std::mt19937_64 rng(99);
  std::normal_distribution<double> g(0, 1);
  const Eigen::LLT<Mat<2, 2>> Lq(cvQ(dt, q));
  double grand = 0;
  for (int run = 0; run < runs; ++run) {
    Vec<2> truth(g(rng), g(rng));
    KalmanFilter<2> kf;
    kf.initialize(Vec<2>::Zero(), Mat<2, 2>::Identity());
    for (int k = 0; k < steps; ++k) {
      truth = cvPhi(dt) * truth + Lq.matrixL() * Vec<2>(g(rng), g(rng));
      kf.predict(cvPhi(dt), cvQ(dt, q));
      kf.update<1>(Vec<1>(truth(0) + std::sqrt(r) * g(rng)), Mat<1, 2>(1, 0), Mat<1, 1>(r / 100));
      double e = 0;
      nees(kf.x(), truth, kf.P(), e);
      grand += e / (runs * steps);
    }
  }
  EXPECT_GT(grand, averageChiSquareBounds(2, runs).upper);
}

namespace {
// Range-bearing to a fixed beacon from a 2D position (the EKF's non-linear measurement).
Vec<2> rangeBearing(const Vec<4>& x) {
  return Vec<2>(std::hypot(x(0), x(1)), std::atan2(x(1), x(0)));
}
Mat<2, 4> rangeBearingJacobian(const Vec<4>& x) {
  const double r2 = x(0) * x(0) + x(1) * x(1), r = std::sqrt(r2);
  Mat<2, 4> H = Mat<2, 4>::Zero();
  H << x(0) / r, x(1) / r, 0, 0, -x(1) / r2, x(0) / r2, 0, 0;
  return H;
}
// Coordinated-turn-like non-linear dynamics: state (px, py, speed, heading).
Vec<4> turnModel(const Vec<4>& x) {
  const double dt = 0.1, w = 0.2;
  return Vec<4>(x(0) + dt * x(2) * std::cos(x(3)), x(1) + dt * x(2) * std::sin(x(3)), x(2),
                x(3) + dt * w);
}
Mat<4, 4> turnJacobian(const Vec<4>& x) {
  const double dt = 0.1;
  Mat<4, 4> F = Mat<4, 4>::Identity();
  F(0, 2) = dt * std::cos(x(3));
  F(0, 3) = -dt * x(2) * std::sin(x(3));
  F(1, 2) = dt * std::sin(x(3));
  F(1, 3) = dt * x(2) * std::cos(x(3));
  return F;
}
}  // namespace

TEST(ExtendedKalmanFilter, AnalyticJacobiansMatchNumerical) {
  for (const Vec<4>& x : {Vec<4>(10, 5, 3, 0.3), Vec<4>(-4, 2, 1, -2.0), Vec<4>(0.5, -7, 8, 3)}) {
    const MatX Jf = numericalJacobian([](const Vec<4>& s) { return VecX(turnModel(s)); }, x);
    const MatX Jh = numericalJacobian([](const Vec<4>& s) { return VecX(rangeBearing(s)); }, x);
    EXPECT_LT((Jf - MatX(turnJacobian(x))).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((Jh - MatX(rangeBearingJacobian(x))).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(ExtendedKalmanFilter, TracksAManoeuvringTarget) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  Vec<4> truth(20, 10, 5, 0.5);
  ExtendedKalmanFilter<4> ekf;
  ekf.initialize(Vec<4>(21, 9, 4, 0.6), Vec<4>(4, 4, 2, 0.1).asDiagonal());
  const Mat<4, 4> Qd = Vec<4>(1e-4, 1e-4, 1e-4, 1e-6).asDiagonal();
  const Mat<2, 2> R = Vec<2>(0.25, 1e-4).asDiagonal();
  double nis_sum = 0;
  int n = 0;
  for (int k = 0; k < 400; ++k) {
    truth = turnModel(truth);
    ASSERT_EQ(ekf.predict(turnModel, turnJacobian, Qd), Status::kOk);
    const Vec<2> z = rangeBearing(truth) + Vec<2>(0.5 * g(rng), 0.01 * g(rng));
    UpdateReport<2> rep;
    ASSERT_EQ(ekf.update<2>(z, rangeBearing, rangeBearingJacobian, R, &rep), Status::kOk);
    if (k >= 50) {
      nis_sum += rep.nis;
      ++n;
    }
  }
  EXPECT_LT((ekf.x().head<2>() - truth.head<2>()).norm(), 1.5);
  EXPECT_NEAR(nis_sum / n, 2.0, 0.5);  // innovations consistent with S
}

TEST(ExtendedKalmanFilter, NonFiniteModelOutputIsRejected) {
  ExtendedKalmanFilter<1> ekf;
  ekf.initialize(Vec<1>(1.0), Mat<1, 1>(1.0));
  auto bad = [](const Vec<1>&) { return Vec<1>(kNaN); };
  auto jac = [](const Vec<1>&) { return Mat<1, 1>(1.0); };
  EXPECT_EQ(ekf.predict(bad, jac, Mat<1, 1>(0.1)), Status::kNonFinite);
  EXPECT_EQ(ekf.x()(0), 1.0);
  EXPECT_EQ(ekf.update<1>(Vec<1>(1.0), bad, jac, Mat<1, 1>(1.0)), Status::kNonFinite);
  EXPECT_EQ(ekf.x()(0), 1.0);
  EXPECT_EQ(ekf.P()(0, 0), 1.0);
}
