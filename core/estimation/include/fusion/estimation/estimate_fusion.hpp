#pragma once
// Fusion of N independent estimates of one quantity, in information form:
//   P_f^-1 = sum_i P_i^-1,   x_f = P_f sum_i P_i^-1 x_i
// The seed's two-sensor formula  x = s2^2/(s1^2+s2^2) z1 + s1^2/(s1^2+s2^2) z2  is the scalar
// N = 2 case. Its limit cases come out right, not NaN: equal variances average; an exact
// estimate (variance 0) wins outright; exact estimates that disagree are reported inconsistent.
// Estimates must be independent: fusing correlated ones (e.g. filters that share an IMU) this
// way is over-confident; the federated filter's information sharing is what makes it valid.

#include <vector>

#include "fusion/estimation/types.hpp"

namespace fusion::estimation {

struct ScalarEstimate {
  double value = 0;
  double variance = 0;  // >= 0; 0 means exact
};

struct ScalarFusion {
  Status status = Status::kNotInitialized;
  ScalarEstimate estimate;
  std::vector<double> weights;  // x_f = sum_i weights[i] * value_i; sums to 1
};

/// Fuses scalar estimates. Rejects an empty list (kDimensionMismatch), non-finite values or
/// variances (kNonFinite), negative variances (kNotPositiveDefinite), and exact estimates that
/// disagree (kInconsistent).
ScalarFusion fuseScalar(const std::vector<ScalarEstimate>& estimates);

/// The seed's two-sensor case.
inline ScalarFusion fuseTwo(double z1, double variance1, double z2, double variance2) {
  return fuseScalar({{z1, variance1}, {z2, variance2}});
}

struct GaussianEstimate {
  VecX x;
  MatX P;
};

struct VectorFusion {
  Status status = Status::kNotInitialized;
  VecX x;
  MatX P;
};

/// Fuses vector estimates with covariances. Every P_i must be symmetric positive semi-definite.
/// When all are positive definite the information form above is used (Cholesky solves). An
/// estimate that is exact in some direction (singular P_i) is fused in the equivalent covariance
/// form x = xa + Pa (Pa+Pb)^-1 (xb - xa), P = Pa - Pa (Pa+Pb)^-1 Pa, which stays defined; two
/// estimates exact in a common direction must agree there (else kInconsistent).
VectorFusion fuseEstimates(const std::vector<GaussianEstimate>& estimates);

}  // namespace fusion::estimation
