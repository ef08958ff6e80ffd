#pragma once
// Batch least squares for z = H x + v (the seed's static measurement model).
//   weighted:  x = (H' R^-1 H)^-1 H' R^-1 z,  P = (H' R^-1 H)^-1
//   ordinary:  R = I (every measurement weighted equally)
// Solved stably: whiten with the Cholesky factor of R (L^-1 H, L^-1 z), then a column-pivoting
// Householder QR of the whitened system; P from the triangular factor, never an explicit inverse
// of H' R^-1 H. A system that does not determine every unknown reports kRankDeficient and no
// estimate.

#include "fusion/estimation/types.hpp"

namespace fusion::estimation {

struct LeastSquaresResult {
  Status status = Status::kNotInitialized;
  VecX x;           // estimate
  MatX P;           // covariance of the estimate, (H' R^-1 H)^-1
  VecX residuals;   // z - H x (unwhitened)
  double chi2 = 0;  // weighted residual sum of squares r' R^-1 r
  int rank = 0;     // numerical rank of the whitened H
  int dof = 0;      // measurements - unknowns
  /// Estimated variance of unit weight chi2 / dof: about 1 when R is right; for ordinary least
  /// squares (R = I) it estimates the measurement variance, and P * sigma0_squared is the
  /// covariance with that variance.
  double sigma0_squared() const { return dof > 0 ? chi2 / dof : 0.0; }
};

/// Weighted least squares with a full measurement covariance R (symmetric positive definite).
LeastSquaresResult solveWeightedLeastSquares(const MatX& H, const VecX& z, const MatX& R);

/// Weighted least squares with independent measurements of the given variances.
LeastSquaresResult solveDiagonalWeightedLeastSquares(const MatX& H, const VecX& z,
                                                     const VecX& variances);

/// Ordinary least squares (R = I).
LeastSquaresResult solveLeastSquares(const MatX& H, const VecX& z);

}  // namespace fusion::estimation
