#pragma once
// Consistency statistics: NIS and NEES, chi-square distribution functions and quantiles (for
// innovation gates and for Monte-Carlo consistency bounds), for any degrees of freedom.
//
//   NIS  = y' S^-1 y   (innovation y, its covariance S)       ~ chi2(dim y) if the filter is right
//   NEES = e' P^-1 e   (estimation error e = x - x_true, P)   ~ chi2(dim x)
// The mean of M independent NEES values times M is chi2(M n): averageChiSquareBounds() gives the
// two-sided interval the mean must fall in (Bar-Shalom, Li & Kirubarajan, ch. 5.4).

#include <cmath>
#include <limits>

#include "fusion/estimation/types.hpp"

namespace fusion::estimation {

/// Regularized lower incomplete gamma function P(a, x), a > 0, x >= 0. NaN for invalid input.
double regularizedGammaP(double a, double x);
/// Regularized upper incomplete gamma function Q(a, x) = 1 - P(a, x), accurate in the tail.
double regularizedGammaQ(double a, double x);

/// Chi-square cumulative distribution P(X <= x) with dof degrees of freedom (dof > 0).
double chiSquareCdf(double x, double dof);
/// Survival function P(X > x), accurate for small tail probabilities.
double chiSquareSurvival(double x, double dof);
/// Quantile: x with P(X <= x) = p. Throws ConfigError unless 0 < p < 1 and dof > 0 (it is used
/// to set up gates and bounds, not on the hot path). Relative accuracy about 1e-12.
double chiSquareQuantile(double p, double dof);

struct ChiSquareBounds {
  double lower = 0, upper = 0;
};

/// Two-sided bounds at the given confidence for the mean of `samples` independent chi-square
/// statistics of `dof` degrees of freedom each: [q((1-c)/2), q((1+c)/2)] of chi2(samples * dof),
/// divided by samples. Throws ConfigError for dof < 1, samples < 1 or confidence outside (0,1).
ChiSquareBounds averageChiSquareBounds(int dof, int samples, double confidence = 0.95);

/// e' P^-1 e by a Cholesky solve. kNotPositiveDefinite, kNonFinite or kDimensionMismatch when
/// it cannot be formed; `out` is written only on kOk.
template <typename DerivedE, typename DerivedP>
Status normalizedSquare(const Eigen::MatrixBase<DerivedE>& e, const Eigen::MatrixBase<DerivedP>& P,
                        double& out) {
  if (P.rows() != e.size() || P.cols() != e.size() || e.cols() != 1)
    return Status::kDimensionMismatch;
  if (!e.allFinite() || !P.allFinite()) return Status::kNonFinite;
  if (!isSymmetric(P)) return Status::kNotPositiveDefinite;
  Eigen::LLT<typename DerivedP::PlainObject> llt(P);
  if (llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  out = llt.matrixL().solve(e.eval()).squaredNorm();
  return Status::kOk;
}

/// Normalized estimation error squared of an estimate x with covariance P against the truth.
template <typename DerivedX, typename DerivedT, typename DerivedP>
Status nees(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedT>& truth,
            const Eigen::MatrixBase<DerivedP>& P, double& out) {
  if (x.size() != truth.size()) return Status::kDimensionMismatch;
  return normalizedSquare((x - truth).eval(), P, out);
}

/// Normalized innovation squared.
template <typename DerivedY, typename DerivedS>
Status nis(const Eigen::MatrixBase<DerivedY>& y, const Eigen::MatrixBase<DerivedS>& S,
           double& out) {
  return normalizedSquare(y, S, out);
}

}  // namespace fusion::estimation
