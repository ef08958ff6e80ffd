#pragma once
// Eigen aliases and the input checks every estimator runs before touching its state.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "fusion/estimation/status.hpp"

namespace fusion::estimation {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
template <int R, int C>
using Mat = Eigen::Matrix<double, R, C>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// True when every coefficient is finite (no NaN, no infinity).
template <typename Derived>
bool allFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

/// Relative tolerance used to call a matrix symmetric.
inline constexpr double kSymmetryTolerance = 1e-9;

/// True when m is square and symmetric to within kSymmetryTolerance (relative to its largest
/// entry).
template <typename Derived>
bool isSymmetric(const Eigen::MatrixBase<Derived>& m) {
  if (m.rows() != m.cols()) return false;
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= kSymmetryTolerance * scale;
}

/// Checks that a covariance is finite, symmetric and positive definite.
template <typename Derived>
Status checkCovariance(const Eigen::MatrixBase<Derived>& m) {
  if (!m.allFinite()) return Status::kNonFinite;
  if (!isSymmetric(m)) return Status::kNotPositiveDefinite;
  Eigen::LLT<typename Derived::PlainObject> llt(m);
  return llt.info() == Eigen::Success ? Status::kOk : Status::kNotPositiveDefinite;
}

}  // namespace fusion::estimation
