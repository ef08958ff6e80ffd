#pragma once
// Recursive least squares (the seed's "recursive LS estimator"):
//   x(k+1) = x(k) + W(k+1) [z(k+1) - H(k+1) x(k)]
// for vector measurements z = H x + v, v ~ N(0, R), with an optional forgetting factor
// 0 < lambda <= 1 that discounts old data: it minimises sum_k lambda^(N-k) r_k' R^-1 r_k.
// Forgetting is applied as P <- P / lambda before each update, then the shared Joseph-form
// update (kalman.hpp) runs, so RLS is exactly a Kalman filter with Phi = I and Q = 0 (lambda = 1).
// Started from the batch solution of its first measurements (initializeFromBatch), it equals
// batch weighted least squares over all the data.

#include "fusion/estimation/kalman.hpp"
#include "fusion/estimation/least_squares.hpp"

namespace fusion::estimation {

class RecursiveLeastSquares {
 public:
  struct Config {
    double forgetting_factor = 1.0;  // lambda in (0, 1]; 1 = no forgetting
  };

  RecursiveLeastSquares() = default;
  /// Throws ConfigError when the forgetting factor is outside (0, 1].
  explicit RecursiveLeastSquares(const Config& config) { configure(config); }
  void configure(const Config& config);

  /// Prior estimate and covariance (use a large P0 for "no prior").
  Status initialize(const VecX& x0, const MatX& P0);
  /// Starts from the weighted batch solution of a first block of measurements.
  Status initializeFromBatch(const MatX& H, const VecX& z, const MatX& R);

  /// One (vector) measurement. State unchanged unless the status is kOk.
  Status update(const MatX& H, const VecX& z, const MatX& R,
                UpdateReport<Eigen::Dynamic>* report = nullptr);

  const VecX& x() const { return x_; }
  const MatX& P() const { return P_; }
  long updates() const { return updates_; }

 private:
  Config config_;
  VecX x_;
  MatX P_;
  bool initialized_ = false;
  long updates_ = 0;
};

}  // namespace fusion::estimation
