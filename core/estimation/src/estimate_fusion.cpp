#include "fusion/estimation/estimate_fusion.hpp"

#include <Eigen/QR>
#include <cmath>

namespace fusion::estimation {

ScalarFusion fuseScalar(const std::vector<ScalarEstimate>& estimates) {
  ScalarFusion out;
  if (estimates.empty()) {
    out.status = Status::kDimensionMismatch;
    return out;
  }
  std::size_t exact = 0;
  for (const auto& e : estimates) {
    if (!std::isfinite(e.value) || !std::isfinite(e.variance)) {
      out.status = Status::kNonFinite;
      return out;
    }
    if (e.variance < 0) {
      out.status = Status::kNotPositiveDefinite;
      return out;
    }
    if (e.variance == 0) ++exact;
  }
  out.weights.assign(estimates.size(), 0.0);
  if (exact > 0) {
    // The limit sigma_i -> 0: the exact estimates carry all the weight; they must agree.
    double first = 0;
    bool have_first = false;
    for (std::size_t i = 0; i < estimates.size(); ++i) {
      if (estimates[i].variance != 0) continue;
      if (!have_first) {
        first = estimates[i].value;
        have_first = true;
      } else if (std::abs(estimates[i].value - first) > 1e-12 * std::max(1.0, std::abs(first))) {
        out.weights.clear();
        out.status = Status::kInconsistent;
        return out;
      }
      out.weights[i] = 1.0 / static_cast<double>(exact);
    }
    out.estimate = {first, 0.0};
    out.status = Status::kOk;
    return out;
  }
  double information = 0, weighted = 0;
  for (const auto& e : estimates) {
    information += 1.0 / e.variance;
    weighted += e.value / e.variance;
  }
  for (std::size_t i = 0; i < estimates.size(); ++i)
    out.weights[i] = (1.0 / estimates[i].variance) / information;
  out.estimate = {weighted / information, 1.0 / information};
  out.status = Status::kOk;
  return out;
}

namespace {

// Covariance form of fusing two estimates; valid when either covariance is singular. Where
// Pa + Pb is singular both are exact along that direction, and their difference must vanish
// there.
Status fusePair(VecX& xa, MatX& Pa, const VecX& xb, const MatX& Pb) {
  const MatX Ssum = Pa + Pb;
  Eigen::CompleteOrthogonalDecomposition<MatX> cod(Ssum);
  cod.setThreshold(1e-12);
  const MatX Sp = cod.pseudoInverse();
  const VecX d = xb - xa;
  const VecX outside = d - Ssum * (Sp * d);
  if (outside.norm() > 1e-9 * std::max(1.0, d.norm())) return Status::kInconsistent;
  const MatX G = Pa * Sp;
  xa += G * d;
  Pa = Pa - G * Pa;
  Pa = 0.5 * (Pa + Pa.transpose()).eval();
  return Status::kOk;
}

}  // namespace

VectorFusion fuseEstimates(const std::vector<GaussianEstimate>& estimates) {
  VectorFusion out;
  if (estimates.empty()) {
    out.status = Status::kDimensionMismatch;
    return out;
  }
  const auto n = estimates.front().x.size();
  bool all_definite = true;
  for (const auto& e : estimates) {
    if (e.x.size() != n || e.P.rows() != n || e.P.cols() != n || n == 0) {
      out.status = Status::kDimensionMismatch;
      return out;
    }
    if (!e.x.allFinite() || !e.P.allFinite()) {
      out.status = Status::kNonFinite;
      return out;
    }
    if (!isSymmetric(e.P)) {
      out.status = Status::kNotPositiveDefinite;
      return out;
    }
    if (Eigen::LLT<MatX>(e.P).info() != Eigen::Success) {
      all_definite = false;
      Eigen::LDLT<MatX> ldlt(e.P);
      const double scale = std::max(1.0, e.P.cwiseAbs().maxCoeff());
      if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() < -1e-12 * scale) {
        out.status = Status::kNotPositiveDefinite;
        return out;
      }
    }
  }
  if (all_definite) {
    MatX Y = MatX::Zero(n, n);
    VecX y = VecX::Zero(n);
    for (const auto& e : estimates) {
      Eigen::LLT<MatX> llt(e.P);
      Y += llt.solve(MatX::Identity(n, n));
      y += llt.solve(e.x);
    }
    Y = 0.5 * (Y + Y.transpose()).eval();
    Eigen::LLT<MatX> info(Y);
    if (info.info() != Eigen::Success) {
      out.status = Status::kNotPositiveDefinite;
      return out;
    }
    out.P = info.solve(MatX::Identity(n, n));
    out.P = 0.5 * (out.P + out.P.transpose()).eval();
    out.x = info.solve(y);
    out.status = Status::kOk;
    return out;
  }
  out.x = estimates.front().x;
  out.P = estimates.front().P;
  for (std::size_t i = 1; i < estimates.size(); ++i) {
    const Status s = fusePair(out.x, out.P, estimates[i].x, estimates[i].P);
    if (!ok(s)) {
      out = VectorFusion{};
      out.status = s;
      return out;
    }
  }
  out.status = Status::kOk;
  return out;
}

}  // namespace fusion::estimation
