#pragma once
// Steady-state Kalman filter: for a time-invariant model the covariance and gain converge, so
// they can be computed once, offline, from the discrete algebraic Riccati equation (DARE)
//   P = Phi P Phi' - Phi P H' (H P H' + R)^-1 H P Phi' + Qd      (P: a-priori covariance)
// and the filter then runs with the fixed gain K = P H' (H P H' + R)^-1: the seed's
// "P and K fixed, and pre-computed; a sub-optimal solution" during the transient.

#include "fusion/estimation/types.hpp"

namespace fusion::estimation {

struct RiccatiSolution {
  Status status = Status::kNotConverged;
  MatX P_prior;  // steady a-priori covariance (the DARE solution)
  MatX P_post;   // steady a-posteriori covariance (I - K H) P_prior
  MatX K;        // steady gain
  int iterations = 0;
  double residual = 0;  // max |DARE(P) - P| / max(1, max|P|) at the solution
};

/// Solves the filter DARE by the structure-preserving doubling algorithm (quadratic
/// convergence). Needs (Phi, H) detectable and (Phi, Qd^1/2) stabilizable; otherwise, or for bad
/// input, status says why (kNotConverged, kNotPositiveDefinite, kDimensionMismatch, kNonFinite).
RiccatiSolution solveDiscreteRiccati(const MatX& Phi, const MatX& H, const MatX& Qd, const MatX& R,
                                     int max_iterations = 100, double tolerance = 1e-12);

/// Fixed-gain filter: x- = Phi x + Lambda u; x = x- + K (z - H x-).
class SteadyStateKalmanFilter {
 public:
  /// Solves the DARE once. Throws ConfigError when the model has no steady state.
  void configure(const MatX& Phi, const MatX& H, const MatX& Qd, const MatX& R);

  Status initialize(const VecX& x0);
  Status predict(const VecX& Lambda_u);
  Status predict() { return predict(VecX::Zero(Phi_.rows())); }
  Status update(const VecX& z);

  const VecX& x() const { return x_; }
  /// The steady a-posteriori covariance; the true covariance only once the transient is over.
  const MatX& P() const { return solution_.P_post; }
  const MatX& gain() const { return solution_.K; }
  const RiccatiSolution& solution() const { return solution_; }

 private:
  MatX Phi_, H_;
  RiccatiSolution solution_;
  VecX x_;
  bool configured_ = false, initialized_ = false;
};

}  // namespace fusion::estimation
