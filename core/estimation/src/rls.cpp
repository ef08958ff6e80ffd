#include "fusion/estimation/rls.hpp"

#include <string>

namespace fusion::estimation {

void RecursiveLeastSquares::configure(const Config& config) {
  if (!(config.forgetting_factor > 0.0 && config.forgetting_factor <= 1.0))
    throw ConfigError("rls.forgetting_factor", "must be in (0, 1]",
                      std::to_string(config.forgetting_factor));
  config_ = config;
}

Status RecursiveLeastSquares::initialize(const VecX& x0, const MatX& P0) {
  if (P0.rows() != x0.size() || P0.cols() != x0.size()) return Status::kDimensionMismatch;
  if (!x0.allFinite()) return Status::kNonFinite;
  const Status s = checkCovariance(P0);
  if (!ok(s)) return s;
  x_ = x0;
  P_ = P0;
  initialized_ = true;
  updates_ = 0;
  return Status::kOk;
}

Status RecursiveLeastSquares::initializeFromBatch(const MatX& H, const VecX& z, const MatX& R) {
  const LeastSquaresResult batch = solveWeightedLeastSquares(H, z, R);
  if (!ok(batch.status)) return batch.status;
  return initialize(batch.x, batch.P);
}

Status RecursiveLeastSquares::update(const MatX& H, const VecX& z, const MatX& R,
                                     UpdateReport<Eigen::Dynamic>* report) {
  if (!initialized_) return Status::kNotInitialized;
  if (H.cols() != x_.size() || H.rows() != z.size()) return Status::kDimensionMismatch;
  if (!z.allFinite() || !H.allFinite()) return Status::kNonFinite;
  // Work on copies so that a rejected sample leaves the estimator as it was.
  VecX x = x_;
  MatX P = P_ / config_.forgetting_factor;
  const Status s =
      josephUpdate<Eigen::Dynamic, Eigen::Dynamic>(x, P, VecX(z - H * x_), H, R, kNoGate, report);
  if (!ok(s)) return s;
  x_ = std::move(x);
  P_ = std::move(P);
  ++updates_;
  return Status::kOk;
}

}  // namespace fusion::estimation
