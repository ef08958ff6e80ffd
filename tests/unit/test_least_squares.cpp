#include <gtest/gtest.h>

#include <Eigen/LU>

#include <limits>
#include <random>

#include "fusion/estimation/least_squares.hpp"
#include "fusion/estimation/rls.hpp"

using namespace fusion::estimation;

namespace {

// The seed's gyro line fit z = a w + b on a rate table, with noise of known sigma.
struct LineData {
  MatX H;
  VecX z, variances;
};

LineData makeLine(int n, double a, double b, unsigned seed, bool heteroscedastic) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  LineData d{MatX(n, 2), VecX(n), VecX(n)};
  for (int i = 0; i < n; ++i) {
    const double w = -100.0 + 200.0 * i / (n - 1);
    const double sigma = heteroscedastic ? 0.01 + 0.0005 * std::abs(w) : 0.02;
    d.H(i, 0) = w;
    d.H(i, 1) = 1.0;
    d.variances(i) = sigma * sigma;
    d.z(i) = a * w + b + sigma * noise(rng);
  }
  return d;
}

// Largest covariance difference relative to sqrt(P_ii P_jj) of the reference.
double covarianceError(const MatX& P, const MatX& ref) {
  const VecX s = ref.diagonal().cwiseSqrt();
  return ((P - ref).array() / (s * s.transpose()).array()).abs().maxCoeff();
}

}  // namespace

TEST(LeastSquares, ExactDataRecoversParameters) {
  MatX H(3, 2);
  H << 1, 1, 2, 1, 3, 1;
  VecX z(3);
  z << 3, 5, 7;  // z = 2 w + 1
  const auto r = solveLeastSquares(H, z);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(r.x(0), 2.0, 1e-13);
  EXPECT_NEAR(r.x(1), 1.0, 1e-13);
  EXPECT_NEAR(r.chi2, 0.0, 1e-20);
  EXPECT_EQ(r.rank, 2);
  EXPECT_EQ(r.dof, 1);
}

TEST(LeastSquares, MatchesNormalEquations) {
  const LineData d = makeLine(50, 0.025, 2.5, 7, true);
  const auto r = solveDiagonalWeightedLeastSquares(d.H, d.z, d.variances);
  ASSERT_EQ(r.status, Status::kOk);
  const MatX Rinv = d.variances.cwiseInverse().asDiagonal();
  const MatX info = d.H.transpose() * Rinv * d.H;
  const MatX P = info.inverse();
  const VecX x = P * d.H.transpose() * Rinv * d.z;
  EXPECT_LT((r.x - x).norm(), 1e-10);
  EXPECT_LT(covarianceError(r.P, P), 1e-9);
  // Full-R and diagonal-variance forms agree.
  const auto full = solveWeightedLeastSquares(d.H, d.z, MatX(d.variances.asDiagonal()));
  ASSERT_EQ(full.status, Status::kOk);
  EXPECT_LT((full.x - r.x).norm(), 1e-12);
  EXPECT_LT((full.P - r.P).norm(), 1e-12 * r.P.norm());
}

TEST(LeastSquares, WeightingBeatsOrdinaryOnUnequalNoise) {
  // Monte-Carlo: WLS error variance <= OLS error variance, and WLS P matches the spread.
  double ols_err2 = 0, wls_err2 = 0, wls_pred = 0;
  const int runs = 400;
  for (int k = 0; k < runs; ++k) {
    const LineData d = makeLine(40, 0.025, 2.5, 100 + k, true);
    const auto o = solveLeastSquares(d.H, d.z);
    const auto w = solveDiagonalWeightedLeastSquares(d.H, d.z, d.variances);
    ols_err2 += std::pow(o.x(1) - 2.5, 2);
    wls_err2 += std::pow(w.x(1) - 2.5, 2);
    wls_pred += w.P(1, 1);
  }
  EXPECT_LT(wls_err2, ols_err2);
  EXPECT_NEAR(wls_err2 / wls_pred, 1.0, 0.2);
}

TEST(LeastSquares, RankDeficiencyIsReported) {
  MatX H(4, 2);
  H << 1, 2, 2, 4, 3, 6, 4, 8;  // second column = 2 * first
  VecX z = VecX::Ones(4);
  const auto r = solveLeastSquares(H, z);
  EXPECT_EQ(r.status, Status::kRankDeficient);
  EXPECT_EQ(r.rank, 1);
  EXPECT_EQ(r.x.size(), 0);  // no garbage estimate
  // Fewer measurements than unknowns.
  EXPECT_EQ(solveLeastSquares(MatX::Ones(1, 2), VecX::Ones(1)).status, Status::kRankDeficient);
}

TEST(LeastSquares, BadInput) {
  MatX H = MatX::Identity(2, 2);
  VecX z = VecX::Ones(2);
  EXPECT_EQ(solveLeastSquares(H, VecX::Ones(3)).status, Status::kDimensionMismatch);
  VecX zn = z;
  zn(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solveLeastSquares(H, zn).status, Status::kNonFinite);
  MatX R = MatX::Identity(2, 2);
  R(1, 1) = -1;
  EXPECT_EQ(solveWeightedLeastSquares(H, z, R).status, Status::kNotPositiveDefinite);
  MatX Rasym = MatX::Identity(2, 2);
  Rasym(0, 1) = 0.3;
  EXPECT_EQ(solveWeightedLeastSquares(H, z, Rasym).status, Status::kNotPositiveDefinite);
  EXPECT_EQ(solveDiagonalWeightedLeastSquares(H, z, VecX::Zero(2)).status,
            Status::kNotPositiveDefinite);
  EXPECT_EQ(solveWeightedLeastSquares(H, z, MatX(MatX::Identity(3, 3))).status,
            Status::kDimensionMismatch);
}

TEST(RecursiveLeastSquares, EqualsBatchOnSameData) {
  const LineData d = makeLine(60, 0.025, 2.5, 11, true);
  const auto batch = solveDiagonalWeightedLeastSquares(d.H, d.z, d.variances);
  RecursiveLeastSquares rls;
  const int n0 = 2;
  ASSERT_EQ(rls.initializeFromBatch(d.H.topRows(n0), d.z.head(n0),
                                    MatX(d.variances.head(n0).asDiagonal())),
            Status::kOk);
  for (int i = n0; i < d.H.rows(); ++i)
    ASSERT_EQ(rls.update(d.H.row(i), d.z.segment(i, 1), MatX::Constant(1, 1, d.variances(i))),
              Status::kOk);
  EXPECT_LT(((rls.x() - batch.x).array() / batch.P.diagonal().cwiseSqrt().array()).abs().maxCoeff(),
            1e-8);
  EXPECT_LT(covarianceError(rls.P(), batch.P), 1e-8);
}

TEST(RecursiveLeastSquares, VectorMeasurementsEqualBatch) {
  // Three unknowns, measurements arriving three at a time with a full R.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d truth(1.0, -2.0, 0.5);
  MatX R(3, 3);
  R << 0.04, 0.01, 0, 0.01, 0.09, 0.02, 0, 0.02, 0.01;
  const Eigen::LLT<MatX> L(R);
  const int blocks = 20;
  MatX Hall(3 * blocks, 3);
  VecX zall(3 * blocks);
  MatX Rall = MatX::Zero(3 * blocks, 3 * blocks);
  for (int b = 0; b < blocks; ++b) {
    MatX H(3, 3);
    for (int i = 0; i < 9; ++i)
      H(i / 3, i % 3) = g(rng);
    VecX v(3);
    for (int i = 0; i < 3; ++i)
      v(i) = g(rng);
    Hall.middleRows(3 * b, 3) = H;
    zall.segment(3 * b, 3) = H * truth + MatX(L.matrixL()) * v;
    Rall.block(3 * b, 3 * b, 3, 3) = R;
  }
  const auto batch = solveWeightedLeastSquares(Hall, zall, Rall);
  RecursiveLeastSquares rls;
  ASSERT_EQ(rls.initializeFromBatch(Hall.topRows(3), zall.head(3), R), Status::kOk);
  for (int b = 1; b < blocks; ++b)
    ASSERT_EQ(rls.update(Hall.middleRows(3 * b, 3), zall.segment(3 * b, 3), R), Status::kOk);
  EXPECT_LT((rls.x() - batch.x).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((rls.P() - batch.P).cwiseAbs().maxCoeff(), 1e-10 * batch.P.cwiseAbs().maxCoeff());
}

TEST(RecursiveLeastSquares, ForgettingTracksAChange) {
  // A parameter that steps from 1 to 3 halfway: lambda = 0.9 follows it, lambda = 1 averages.
  RecursiveLeastSquares keep, forget({0.9});
  const VecX x0 = VecX::Zero(1);
  const MatX P0 = MatX::Constant(1, 1, 1e6);
  keep.initialize(x0, P0);
  forget.initialize(x0, P0);
  const MatX H = MatX::Ones(1, 1), R = MatX::Constant(1, 1, 0.01);
  for (int i = 0; i < 200; ++i) {
    const VecX z = VecX::Constant(1, i < 100 ? 1.0 : 3.0);
    keep.update(H, z, R);
    forget.update(H, z, R);
  }
  EXPECT_NEAR(forget.x()(0), 3.0, 1e-3);
  EXPECT_NEAR(keep.x()(0), 2.0, 1e-2);
  // Forgetting: the information settles at R^-1 / (1 - lambda), not growing without bound.
  EXPECT_NEAR(forget.P()(0, 0), 0.01 * (1 - 0.9), 1e-6);
}

TEST(RecursiveLeastSquares, BadInputLeavesStateUnchanged) {
  EXPECT_THROW(RecursiveLeastSquares({0.0}), ConfigError);
  EXPECT_THROW(RecursiveLeastSquares({1.5}), ConfigError);
  RecursiveLeastSquares rls({0.95});
  EXPECT_EQ(rls.update(MatX::Ones(1, 1), VecX::Ones(1), MatX::Ones(1, 1)), Status::kNotInitialized);
  ASSERT_EQ(rls.initialize(VecX::Zero(2), MatX::Identity(2, 2)), Status::kOk);
  const VecX x = rls.x();
  const MatX P = rls.P();
  EXPECT_EQ(rls.update(MatX::Ones(1, 3), VecX::Ones(1), MatX::Ones(1, 1)),
            Status::kDimensionMismatch);
  EXPECT_EQ(rls.update(MatX::Ones(1, 2), VecX::Constant(1, NAN), MatX::Ones(1, 1)),
            Status::kNonFinite);
  EXPECT_EQ(rls.update(MatX::Ones(1, 2), VecX::Ones(1), MatX::Constant(1, 1, -1)),
            Status::kNotPositiveDefinite);
  EXPECT_EQ(rls.x(), x);
  EXPECT_EQ(rls.P(), P);
  EXPECT_EQ(rls.initialize(VecX::Zero(2), -MatX::Identity(2, 2)), Status::kNotPositiveDefinite);
}
