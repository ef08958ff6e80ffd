#include <gtest/gtest.h>

#include "fusion/estimation/consistency.hpp"

using namespace fusion::estimation;

TEST(ChiSquare, QuantilesMatchTables) {
  // Reference values computed independently with mpmath (30 digits, bisection on gammainc).
  struct Case {
    double p, dof, x;
  } cases[] = {
      {0.95, 1, 3.841458820694124},     {0.95, 2, 5.991464547107979},
      {0.95, 3, 7.814727903251178},     {0.999, 1, 10.82756617066273},
      {0.999, 3, 16.26623619623813},    {0.95, 10, 18.30703805327515},
      {0.05, 10, 3.94029913611906},     {0.99, 15, 30.57791416689249},
      {0.025, 100, 74.22192747492373},  {0.975, 100, 129.5611971858366},
      {0.5, 1, 0.454936423119572},      {1e-6, 2, 2.000001000000667e-06},
      {0.999999, 6, 38.25833637714585}, {0.975, 1000, 1089.530912774913},
  };
  for (const auto& c : cases)
    EXPECT_NEAR(chiSquareQuantile(c.p, c.dof), c.x, 1e-9 * std::max(1.0, c.x))
        << "p=" << c.p << " dof=" << c.dof;
}

TEST(ChiSquare, CdfAndQuantileAreInverseForManyDof) {
  for (double dof : {0.5, 1.0, 2.0, 3.0, 7.0, 15.0, 16.0, 50.0, 100.0, 300.0, 2000.0, 30000.0})
    for (double p : {1e-4, 0.01, 0.025, 0.3, 0.5, 0.9, 0.975, 0.999, 1 - 1e-7}) {
      const double x = chiSquareQuantile(p, dof);
      if (p > 0.5)
        EXPECT_NEAR(chiSquareSurvival(x, dof), 1 - p, 1e-10 * (1 - p)) << dof << " " << p;
      else
        EXPECT_NEAR(chiSquareCdf(x, dof), p, 1e-10 * p) << dof << " " << p;
    }
}

TEST(ChiSquare, ClosedFormForTwoDof) {
  // chi2(2) is exponential with mean 2: CDF = 1 - exp(-x/2).
  for (double x : {0.01, 0.5, 2.0, 10.0, 40.0}) {
    EXPECT_NEAR(chiSquareCdf(x, 2), 1 - std::exp(-x / 2), 1e-15);
    EXPECT_NEAR(chiSquareSurvival(x, 2) / std::exp(-x / 2), 1.0, 1e-13);
  }
}

TEST(ChiSquare, BadArguments) {
  EXPECT_THROW(chiSquareQuantile(0.0, 3), ConfigError);
  EXPECT_THROW(chiSquareQuantile(1.0, 3), ConfigError);
  EXPECT_THROW(chiSquareQuantile(0.5, 0), ConfigError);
  EXPECT_THROW(chiSquareQuantile(NAN, 3), ConfigError);
  EXPECT_TRUE(std::isnan(regularizedGammaP(-1, 1)));
  EXPECT_THROW(averageChiSquareBounds(0, 10), ConfigError);
  EXPECT_THROW(averageChiSquareBounds(3, 0), ConfigError);
  EXPECT_THROW(averageChiSquareBounds(3, 10, 1.0), ConfigError);
}

TEST(ChiSquare, AverageBoundsForMonteCarlo) {
  // 50 runs of a 2-state filter: the classic [1.5, 2.6] interval (Bar-Shalom et al.).
  const auto b = averageChiSquareBounds(2, 50, 0.95);
  EXPECT_NEAR(b.lower, 74.22192747492373 / 50, 1e-9);
  EXPECT_NEAR(b.upper, 129.5611971858366 / 50, 1e-9);
}

TEST(Nees, ValueAndBadInput) {
  Eigen::Vector2d x(1, 2), truth(0, 0);
  Eigen::Matrix2d P;
  P << 4, 0, 0, 1;
  double e = -1;
  ASSERT_EQ(nees(x, truth, P, e), Status::kOk);
  EXPECT_NEAR(e, 1.0 / 4 + 4.0, 1e-15);
  Eigen::Matrix2d bad = -P;
  EXPECT_EQ(nees(x, truth, bad, e), Status::kNotPositiveDefinite);
  EXPECT_EQ(nis(Eigen::VectorXd::Ones(3), Eigen::MatrixXd(P), e), Status::kDimensionMismatch);
  x(0) = NAN;
  EXPECT_EQ(nees(x, truth, P, e), Status::kNonFinite);
  EXPECT_NEAR(e, 4.25, 1e-15);  // untouched on failure
}
