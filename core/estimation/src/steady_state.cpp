#include "fusion/estimation/steady_state.hpp"

#include <Eigen/LU>
#include <string>

namespace fusion::estimation {
namespace {

// One evaluation of the Riccati map P -> Phi P Phi' - Phi P H' S^-1 H P Phi' + Qd.
MatX riccatiMap(const MatX& P, const MatX& Phi, const MatX& H, const MatX& Qd, const MatX& R) {
  const MatX S = H * P * H.transpose() + R;
  const MatX PHt = P * H.transpose();
  const MatX gain_term = PHt * S.ldlt().solve(PHt.transpose());
  return Phi * (P - gain_term) * Phi.transpose() + Qd;
}

}  // namespace

RiccatiSolution solveDiscreteRiccati(const MatX& Phi, const MatX& H, const MatX& Qd, const MatX& R,
                                     int max_iterations, double tolerance) {
  RiccatiSolution out;
  const auto n = Phi.rows();
  const auto m = H.rows();
  if (Phi.cols() != n || H.cols() != n || Qd.rows() != n || Qd.cols() != n || R.rows() != m ||
      R.cols() != m) {
    out.status = Status::kDimensionMismatch;
    return out;
  }
  if (!Phi.allFinite() || !H.allFinite() || !Qd.allFinite() || !R.allFinite()) {
    out.status = Status::kNonFinite;
    return out;
  }
  if (!ok(checkCovariance(R)) || !isSymmetric(Qd) ||
      Qd.ldlt().vectorD().minCoeff() < -kSymmetryTolerance * std::max(1.0, Qd.norm())) {
    out.status = Status::kNotPositiveDefinite;
    return out;
  }
  // Doubling on the dual control DARE X = A' X (I + G X)^-1 A + Hq, A = Phi', G = H' R^-1 H,
  // Hq = Qd. H_k converges to X = P_prior.
  MatX A = Phi.transpose();
  MatX G = H.transpose() * R.llt().solve(H);
  MatX Hq = Qd;
  const MatX I = MatX::Identity(n, n);
  for (int k = 1; k <= max_iterations; ++k) {
    Eigen::PartialPivLU<MatX> lu(I + G * Hq);
    const MatX W1 = lu.solve(A);  // (I + G H)^-1 A
    const MatX W2 = lu.solve(G);  // (I + G H)^-1 G
    const MatX A_next = A * W1;
    const MatX G_next = G + A * W2 * A.transpose();
    const MatX H_next = Hq + A.transpose() * Hq * W1;
    const double change = (H_next - Hq).cwiseAbs().maxCoeff();
    const double scale = std::max(1.0, H_next.cwiseAbs().maxCoeff());
    A = A_next;
    G = 0.5 * (G_next + G_next.transpose());
    Hq = 0.5 * (H_next + H_next.transpose());
    out.iterations = k;
    if (!Hq.allFinite()) break;
    if (change <= tolerance * scale) {
      out.P_prior = Hq;
      const MatX S = H * Hq * H.transpose() + R;
      out.K = S.llt().solve(H * Hq).transpose();
      out.P_post = (I - out.K * H) * Hq;
      out.P_post = 0.5 * (out.P_post + out.P_post.transpose()).eval();
      out.residual = (riccatiMap(Hq, Phi, H, Qd, R) - Hq).cwiseAbs().maxCoeff() / scale;
      // A solution that does not satisfy the equation (e.g. an undetectable mode) is refused.
      out.status = (out.residual <= 1e-8 && ok(checkCovariance(out.P_prior)))
                       ? Status::kOk
                       : Status::kNotConverged;
      return out;
    }
  }
  out.status = Status::kNotConverged;
  return out;
}

void SteadyStateKalmanFilter::configure(const MatX& Phi, const MatX& H, const MatX& Qd,
                                        const MatX& R) {
  RiccatiSolution sol = solveDiscreteRiccati(Phi, H, Qd, R);
  if (!ok(sol.status))
    throw ConfigError("steady_state_kalman_filter.model",
                      "the discrete algebraic Riccati equation must have a stabilizing solution "
                      "((Phi,H) detectable, (Phi,Qd) stabilizable, R positive definite)",
                      toString(sol.status));
  Phi_ = Phi;
  H_ = H;
  solution_ = std::move(sol);
  configured_ = true;
  initialized_ = false;
}

Status SteadyStateKalmanFilter::initialize(const VecX& x0) {
  if (!configured_) return Status::kNotInitialized;
  if (x0.size() != Phi_.rows()) return Status::kDimensionMismatch;
  if (!x0.allFinite()) return Status::kNonFinite;
  x_ = x0;
  initialized_ = true;
  return Status::kOk;
}

Status SteadyStateKalmanFilter::predict(const VecX& Lambda_u) {
  if (!initialized_) return Status::kNotInitialized;
  if (Lambda_u.size() != x_.size()) return Status::kDimensionMismatch;
  if (!Lambda_u.allFinite()) return Status::kNonFinite;
  x_ = Phi_ * x_ + Lambda_u;
  return Status::kOk;
}

Status SteadyStateKalmanFilter::update(const VecX& z) {
  if (!initialized_) return Status::kNotInitialized;
  if (z.size() != H_.rows()) return Status::kDimensionMismatch;
  if (!z.allFinite()) return Status::kNonFinite;
  x_ += solution_.K * (z - H_ * x_);
  return Status::kOk;
}

}  // namespace fusion::estimation
