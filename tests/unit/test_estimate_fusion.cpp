#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <limits>

#include "fusion/estimation/estimate_fusion.hpp"

using namespace fusion::estimation;

TEST(FuseScalar, SeedTwoSensorFormula) {
  // GIVEN z1 with sigma1 = 2, z2 with sigma2 = 1
  const double z1 = 10.0, z2 = 12.0, v1 = 4.0, v2 = 1.0;
  // WHEN fused
  const ScalarFusion f = fuseTwo(z1, v1, z2, v2);
  // THEN x = s2^2/(s1^2+s2^2) z1 + s1^2/(s1^2+s2^2) z2 and 1/P = 1/s1^2 + 1/s2^2
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_NEAR(f.estimate.value, v2 / (v1 + v2) * z1 + v1 / (v1 + v2) * z2, 1e-14);
  EXPECT_NEAR(f.estimate.variance, v1 * v2 / (v1 + v2), 1e-14);
  EXPECT_NEAR(f.weights[0], 0.2, 1e-15);
  EXPECT_NEAR(f.weights[1], 0.8, 1e-15);
}

TEST(FuseScalar, EqualVariancesAverage) {
  const ScalarFusion f = fuseTwo(3.0, 0.5, 5.0, 0.5);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_DOUBLE_EQ(f.estimate.value, 4.0);
  EXPECT_DOUBLE_EQ(f.estimate.variance, 0.25);
}

TEST(FuseScalar, ExactMeasurementWinsNotNaN) {
  const ScalarFusion f = fuseTwo(3.0, 0.0, 5.0, 2.0);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_EQ(f.estimate.value, 3.0);
  EXPECT_EQ(f.estimate.variance, 0.0);
  EXPECT_EQ(f.weights[0], 1.0);
  EXPECT_EQ(f.weights[1], 0.0);
}

TEST(FuseScalar, TwoAgreeingExactMeasurements) {
  const ScalarFusion f = fuseTwo(3.0, 0.0, 3.0, 0.0);
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_EQ(f.estimate.value, 3.0);
  EXPECT_EQ(f.estimate.variance, 0.0);
}

TEST(FuseScalar, ContradictingExactMeasurementsAreInconsistent) {
  EXPECT_EQ(fuseTwo(3.0, 0.0, 4.0, 0.0).status, Status::kInconsistent);
}

TEST(FuseScalar, NEstimatesMatchSequentialPairs) {
  const std::vector<ScalarEstimate> e = {{1.0, 1.0}, {2.0, 0.5}, {4.0, 3.0}, {-1.0, 9.0}};
  const ScalarFusion all = fuseScalar(e);
  ScalarEstimate seq = e[0];
  for (std::size_t i = 1; i < e.size(); ++i)
    seq = fuseScalar({seq, e[i]}).estimate;
  ASSERT_EQ(all.status, Status::kOk);
  EXPECT_NEAR(all.estimate.value, seq.value, 1e-14);
  EXPECT_NEAR(all.estimate.variance, seq.variance, 1e-14);
  double wsum = 0;
  for (double w : all.weights)
    wsum += w;
  EXPECT_NEAR(wsum, 1.0, 1e-15);
  // Fused variance never exceeds the smallest input variance.
  EXPECT_LT(all.estimate.variance, 0.5);
}

TEST(FuseScalar, BadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(fuseScalar({}).status, Status::kDimensionMismatch);
  EXPECT_EQ(fuseTwo(nan, 1, 2, 1).status, Status::kNonFinite);
  EXPECT_EQ(fuseTwo(1, inf, 2, 1).status, Status::kNonFinite);
  EXPECT_EQ(fuseTwo(1, -1, 2, 1).status, Status::kNotPositiveDefinite);
}

TEST(FuseEstimates, InformationFormMatchesClosedForm) {
  VecX x1(2), x2(2);
  x1 << 1, 2;
  x2 << 3, -1;
  MatX P1(2, 2), P2(2, 2);
  P1 << 2, 0.5, 0.5, 1;
  P2 << 1, -0.2, -0.2, 3;
  const VectorFusion f = fuseEstimates({{x1, P1}, {x2, P2}});
  ASSERT_EQ(f.status, Status::kOk);
  const MatX Pf = (P1.inverse() + P2.inverse()).inverse();
  const VecX xf = Pf * (P1.inverse() * x1 + P2.inverse() * x2);
  EXPECT_LT((f.P - Pf).norm(), 1e-12);
  EXPECT_LT((f.x - xf).norm(), 1e-12);
}

TEST(FuseEstimates, DiagonalReducesToScalarPerAxis) {
  VecX x1(2), x2(2);
  x1 << 10, 0;
  x2 << 12, 4;
  MatX P1 = VecX((VecX(2) << 4, 1).finished()).asDiagonal();
  MatX P2 = VecX((VecX(2) << 1, 1).finished()).asDiagonal();
  const VectorFusion f = fuseEstimates({{x1, P1}, {x2, P2}});
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_NEAR(f.x(0), fuseTwo(10, 4, 12, 1).estimate.value, 1e-13);
  EXPECT_NEAR(f.x(1), 2.0, 1e-13);
  EXPECT_NEAR(f.P(0, 0), 0.8, 1e-13);
}

TEST(FuseEstimates, ExactInOneDirectionStaysDefined) {
  // x1 exact along axis 0 only; x2 ordinary.
  VecX x1(2), x2(2);
  x1 << 5, 0;
  x2 << 7, 2;
  MatX P1(2, 2), P2 = MatX::Identity(2, 2);
  P1 << 0, 0, 0, 1;
  const VectorFusion f = fuseEstimates({{x1, P1}, {x2, P2}});
  ASSERT_EQ(f.status, Status::kOk);
  EXPECT_NEAR(f.x(0), 5.0, 1e-12);
  EXPECT_NEAR(f.x(1), 1.0, 1e-12);
  EXPECT_NEAR(f.P(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(f.P(1, 1), 0.5, 1e-12);
  EXPECT_TRUE(f.x.allFinite() && f.P.allFinite());
}

TEST(FuseEstimates, ContradictingExactDirectionsAreInconsistent) {
  VecX x1(1), x2(1);
  x1 << 1;
  x2 << 2;
  MatX Z = MatX::Zero(1, 1);
  EXPECT_EQ(fuseEstimates({{x1, Z}, {x2, Z}}).status, Status::kInconsistent);
}

TEST(FuseEstimates, BadInput) {
  VecX x(2);
  x << 1, 2;
  MatX P = MatX::Identity(2, 2);
  MatX nonsym = P;
  nonsym(0, 1) = 0.5;
  MatX indefinite = P;
  indefinite(1, 1) = -1;
  VecX xnan = x;
  xnan(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fuseEstimates({}).status, Status::kDimensionMismatch);
  EXPECT_EQ(fuseEstimates({{x, P}, {VecX::Zero(3), MatX::Identity(3, 3)}}).status,
            Status::kDimensionMismatch);
  EXPECT_EQ(fuseEstimates({{x, P}, {xnan, P}}).status, Status::kNonFinite);
  EXPECT_EQ(fuseEstimates({{x, P}, {x, nonsym}}).status, Status::kNotPositiveDefinite);
  EXPECT_EQ(fuseEstimates({{x, P}, {x, indefinite}}).status, Status::kNotPositiveDefinite);
}
