#include "fusion/estimation/least_squares.hpp"

#include <Eigen/QR>

namespace fusion::estimation {
namespace {

// Solves the already-whitened system Hw x = zw. Fills x, P, rank, dof, status.
LeastSquaresResult solveWhitened(const MatX& Hw, const VecX& zw) {
  LeastSquaresResult out;
  const auto m = Hw.rows();
  const auto n = Hw.cols();
  out.dof = static_cast<int>(m - n);
  Eigen::ColPivHouseholderQR<MatX> qr(Hw);
  out.rank = static_cast<int>(qr.rank());
  if (n == 0 || out.rank < n) {
    out.status = Status::kRankDeficient;
    return out;
  }
  out.x = qr.solve(zw);
  // Hw Pi = Q Rq  =>  (Hw' Hw)^-1 = Pi (Rq' Rq)^-1 Pi'. Rinv = Rq^-1 by a triangular solve.
  const auto Rq = qr.matrixR().topLeftCorner(n, n).template triangularView<Eigen::Upper>();
  const MatX Rinv = Rq.solve(MatX::Identity(n, n));
  const MatX Pperm = Rinv * Rinv.transpose();
  const auto& perm = qr.colsPermutation();
  out.P = perm * Pperm * perm.transpose();
  out.P = 0.5 * (out.P + out.P.transpose()).eval();
  out.chi2 = (zw - Hw * out.x).squaredNorm();
  out.status = Status::kOk;
  return out;
}

bool sizesOk(const MatX& H, const VecX& z) {
  return H.rows() == z.size() && H.cols() > 0;
}

}  // namespace

LeastSquaresResult solveWeightedLeastSquares(const MatX& H, const VecX& z, const MatX& R) {
  LeastSquaresResult out;
  if (!sizesOk(H, z) || R.rows() != z.size() || R.cols() != z.size()) {
    out.status = Status::kDimensionMismatch;
    return out;
  }
  if (!H.allFinite() || !z.allFinite() || !R.allFinite()) {
    out.status = Status::kNonFinite;
    return out;
  }
  if (!isSymmetric(R)) {
    out.status = Status::kNotPositiveDefinite;
    return out;
  }
  Eigen::LLT<MatX> llt(R);
  if (llt.info() != Eigen::Success) {
    out.status = Status::kNotPositiveDefinite;
    return out;
  }
  const MatX Hw = llt.matrixL().solve(H);
  const VecX zw = llt.matrixL().solve(z);
  out = solveWhitened(Hw, zw);
  if (ok(out.status)) out.residuals = z - H * out.x;
  return out;
}

LeastSquaresResult solveDiagonalWeightedLeastSquares(const MatX& H, const VecX& z,
                                                     const VecX& variances) {
  LeastSquaresResult out;
  if (!sizesOk(H, z) || variances.size() != z.size()) {
    out.status = Status::kDimensionMismatch;
    return out;
  }
  if (!H.allFinite() || !z.allFinite() || !variances.allFinite()) {
    out.status = Status::kNonFinite;
    return out;
  }
  if ((variances.array() <= 0.0).any()) {
    out.status = Status::kNotPositiveDefinite;
    return out;
  }
  const VecX w = variances.cwiseSqrt().cwiseInverse();
  out = solveWhitened(w.asDiagonal() * H, w.cwiseProduct(z));
  if (ok(out.status)) out.residuals = z - H * out.x;
  return out;
}

LeastSquaresResult solveLeastSquares(const MatX& H, const VecX& z) {
  LeastSquaresResult out;
  if (!sizesOk(H, z)) {
    out.status = Status::kDimensionMismatch;
    return out;
  }
  if (!H.allFinite() || !z.allFinite()) {
    out.status = Status::kNonFinite;
    return out;
  }
  out = solveWhitened(H, z);
  if (ok(out.status)) out.residuals = z - H * out.x;
  return out;
}

}  // namespace fusion::estimation
