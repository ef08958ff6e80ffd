#pragma once
// The federated filter's fusion step (Carlson), on INS estimates with 15-state error covariances
// (ins_ekf.hpp), as pure functions the integration filter component calls:
//   P_f^-1 = sum_i P_i^-1,   x_f = x_ref (+) P_f sum_i P_i^-1 (x_i (-) x_ref)
// where (-) and (+) take differences in the error-state coordinates (NED metres, m/s, rotation
// vector in NED, biases) around a reference estimate. With the locals' process noise and initial
// covariance scaled by 1/beta_i (sum beta = 1), the fused covariance is conservative although the
// locals share the IMU's errors (no-reset mode); fusion-reset sends (x_f, P_f / beta_i) back.

#include <vector>

#include "fusion/nav/ins_ekf.hpp"

namespace fusion::nav {

struct NavEstimate {
  int64_t t_ns = 0;
  InsState s;
  Vec3 bg = Vec3::Zero(), ba = Vec3::Zero();
  InsEkf::Cov P = InsEkf::Cov::Identity();
};

using ErrorVector = Vec<InsEkf::N>;

/// a (-) ref: the error-state vector that takes ref to a.
ErrorVector errorDifference(const NavEstimate& a, const NavEstimate& ref);
/// ref (+) d.
NavEstimate applyError(const NavEstimate& ref, const ErrorVector& d);

/// Information-weighted fusion of one or more estimates of the same time; the first is the
/// linearization reference. kNotPositiveDefinite when a covariance (or their sum of
/// informations) cannot be inverted; kDimensionMismatch for an empty input.
Status fuseEstimates(const std::vector<const NavEstimate*>& in, NavEstimate* out);

/// The consistency statistic of a local against the fused estimate: e' P_local^-1 e over
/// position, velocity and attitude (chi-square with 9 dof when the local is right).
double consistencyStatistic(const NavEstimate& local, const NavEstimate& fused);

/// From an estimate held by an InsEkf.
inline NavEstimate estimateOf(const InsEkf& f, int64_t t_ns) {
  return NavEstimate{t_ns, f.state(), f.gyroBias(), f.accelBias(), f.covariance()};
}

}  // namespace fusion::nav
