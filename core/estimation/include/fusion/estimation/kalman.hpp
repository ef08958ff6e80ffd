#pragma once
// Linear Kalman filter and extended Kalman filter on fixed-size (or dynamic) Eigen types.
//
// Model (the seed lecture's notation, discrete time):
//   x[k+1] = Phi_k x[k] + Lambda_k u[k] + Gamma_k w[k],  w ~ N(0, Q_k)
//   z[k]   = H_k x[k] + v[k],                            v ~ N(0, R_k)
// Every matrix is passed per call, so time-varying models need nothing special.
//
// One measurement-update mechanism serves the KF, the EKF and recursive least squares:
// josephUpdate() computes the innovation covariance S = H P H' + R, its Cholesky factor, the NIS
// y' S^-1 y, an optional chi-square gate, the gain K = P H' S^-1 (by a solve, never an inverse),
// and the Joseph-form covariance P = (I - K H) P (I - K H)' + K R K', which stays symmetric and
// positive semi-definite for any gain. Invalid input leaves x and P untouched and returns a
// Status; nothing here throws.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "fusion/estimation/types.hpp"

namespace fusion::estimation {

/// Gate value that accepts every innovation.
inline constexpr double kNoGate = std::numeric_limits<double>::infinity();

/// What one measurement update saw: innovation, its covariance, NIS and the gate decision.
template <int M>
struct UpdateReport {
  Vec<M> innovation;                                      // y = z - h(x)
  Mat<M, M> S;                                            // innovation covariance H P H' + R
  double nis = std::numeric_limits<double>::quiet_NaN();  // y' S^-1 y, chi-square with M dof
  bool accepted = false;
};

/// Qd = Gamma Q Gamma': discrete process noise on the state from noise w with covariance Q.
template <int N, int W>
Mat<N, N> processNoise(const Mat<N, W>& Gamma, const Mat<W, W>& Q) {
  return Gamma * Q * Gamma.transpose();
}

/// P <- Phi P Phi' + Qd, kept exactly symmetric. Checks sizes, and finiteness on the result:
/// a NaN or infinity in Phi, Qd (or P) always reaches Phi P Phi' + Qd, and a matrix's sum is
/// non-finite whenever one of its elements is, so one vectorized reduction replaces two
/// element-wise scans of the inputs (160 ns of a 16-state predict). P is untouched on failure.
template <int N>
Status predictCovariance(Mat<N, N>& P, const Mat<N, N>& Phi, const Mat<N, N>& Qd) {
  if (Phi.rows() != P.rows() || Phi.cols() != P.cols() || Qd.rows() != P.rows() ||
      Qd.cols() != P.cols())
    return Status::kDimensionMismatch;
  Mat<N, N> next = Phi * P * Phi.transpose();
  next += Qd;
  if (!std::isfinite(next.sum())) return Status::kNonFinite;
  P = 0.5 * (next + next.transpose());
  return Status::kOk;
}

/// Joseph-form measurement update of (x, P) with innovation y = z - h(x) and Jacobian H.
/// Rejects (state unchanged): sizes that disagree, non-finite y/H/R, R or S not positive
/// definite, and NIS above gate_nis (kRejectedByGate). report, when given, is filled whenever
/// S could be formed, including for a gated rejection.
template <int N, int M>
Status josephUpdate(Vec<N>& x, Mat<N, N>& P, const Vec<M>& y, const Mat<M, N>& H,
                    const Mat<M, M>& R, double gate_nis = kNoGate,
                    UpdateReport<M>* report = nullptr) {
  const auto n = x.size();
  const auto m = y.size();
  if (P.rows() != n || P.cols() != n || H.rows() != m || H.cols() != n || R.rows() != m ||
      R.cols() != m)
    return Status::kDimensionMismatch;
  if (!y.allFinite() || !H.allFinite() || !R.allFinite()) return Status::kNonFinite;
  if (!isSymmetric(R)) return Status::kNotPositiveDefinite;
  {
    Eigen::LLT<Mat<M, M>> r_llt(R);
    if (r_llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  }
  const Mat<N, M> PHt = P * H.transpose();
  Mat<M, M> S = H * PHt;
  S += R;
  S = (0.5 * (S + S.transpose())).eval();
  Eigen::LLT<Mat<M, M>> llt(S);
  if (llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  const Vec<M> whitened = llt.matrixL().solve(y);
  const double nis = whitened.squaredNorm();
  const bool accepted = !(nis > gate_nis);
  if (report) {
    report->innovation = y;
    report->S = S;
    report->nis = nis;
    report->accepted = accepted;
  }
  if (!accepted) return Status::kRejectedByGate;
  // K = P H' S^-1, computed as (S^-1 (P H')')'.
  const Mat<N, M> K = llt.solve(PHt.transpose()).transpose();
  x += K * y;
  Mat<N, N> A = -K * H;
  A.diagonal().array() += 1.0;
  Mat<N, N> next = A * P * A.transpose();
  next += K * R * K.transpose();
  P = 0.5 * (next + next.transpose());
  return Status::kOk;
}

/// State and covariance of a Gaussian estimator, with the shared update.
template <int N>
class GaussianEstimator {
 public:
  /// Sets x0 and P0. Rejects non-finite values, sizes that disagree, and P0 that is not SPD.
  Status initialize(const Vec<N>& x0, const Mat<N, N>& P0) {
    if (P0.rows() != x0.size() || P0.cols() != x0.size()) return Status::kDimensionMismatch;
    if (!x0.allFinite()) return Status::kNonFinite;
    const Status s = checkCovariance(P0);
    if (!ok(s)) return s;
    x_ = x0;
    P_ = P0;
    initialized_ = true;
    return Status::kOk;
  }

  /// Update with an innovation computed by the caller (y = z - h(x), angles wrapped, ...).
  template <int M>
  Status updateWithInnovation(const Vec<M>& y, const Mat<M, N>& H, const Mat<M, M>& R,
                              UpdateReport<M>* report = nullptr, double gate_nis = kNoGate) {
    if (!initialized_) return Status::kNotInitialized;
    return josephUpdate<N, M>(x_, P_, y, H, R, gate_nis, report);
  }

  const Vec<N>& x() const { return x_; }
  const Mat<N, N>& P() const { return P_; }
  bool initialized() const { return initialized_; }
  int size() const { return static_cast<int>(x_.size()); }

 protected:
  Vec<N> x_;
  Mat<N, N> P_;
  bool initialized_ = false;
};

/// Linear Kalman filter. Time-varying: Phi, Lambda u, Qd, H and R are arguments of each call.
template <int N>
class KalmanFilter : public GaussianEstimator<N> {
 public:
  /// x <- Phi x + Lambda_u; P <- Phi P Phi' + Qd (Qd = Gamma Q Gamma', see processNoise()).
  Status predict(const Mat<N, N>& Phi, const Mat<N, N>& Qd, const Vec<N>& Lambda_u) {
    if (!this->initialized_) return Status::kNotInitialized;
    if (Lambda_u.size() != this->x_.size()) return Status::kDimensionMismatch;
    if (!Lambda_u.allFinite()) return Status::kNonFinite;
    const Status s = predictCovariance<N>(this->P_, Phi, Qd);
    if (!ok(s)) return s;
    this->x_ = Phi * this->x_ + Lambda_u;
    return Status::kOk;
  }

  /// Prediction without control input.
  Status predict(const Mat<N, N>& Phi, const Mat<N, N>& Qd) {
    return predict(Phi, Qd, Vec<N>::Zero(this->x_.size()));
  }

  /// The seed's full form: Lambda u and Gamma Q Gamma' from their factors.
  template <int U, int W>
  Status predict(const Mat<N, N>& Phi, const Mat<N, U>& Lambda, const Vec<U>& u,
                 const Mat<N, W>& Gamma, const Mat<W, W>& Q) {
    if (Lambda.rows() != this->x_.size() || Lambda.cols() != u.size() ||
        Gamma.rows() != this->x_.size() || Gamma.cols() != Q.rows() || Q.rows() != Q.cols())
      return Status::kDimensionMismatch;
    if (!Lambda.allFinite() || !u.allFinite()) return Status::kNonFinite;
    return predict(Phi, processNoise<N, W>(Gamma, Q), Vec<N>(Lambda * u));
  }

  /// z = H x + v: innovation z - H x, Joseph update. gate_nis: reject when NIS exceeds it.
  template <int M>
  Status update(const Vec<M>& z, const Mat<M, N>& H, const Mat<M, M>& R,
                UpdateReport<M>* report = nullptr, double gate_nis = kNoGate) {
    if (!this->initialized_) return Status::kNotInitialized;
    if (H.cols() != this->x_.size() || H.rows() != z.size()) return Status::kDimensionMismatch;
    if (!z.allFinite()) return Status::kNonFinite;
    return this->template updateWithInnovation<M>(Vec<M>(z - H * this->x_), H, R, report, gate_nis);
  }
};

/// Extended Kalman filter with user-supplied models and Jacobians.
///   predict: x <- f(x), P <- F P F' + Qd with F = jacobian_f(x) at the prior x
///   update:  y = z - h(x), H = jacobian_h(x), Joseph update
/// f, h and the Jacobians are any callables; check analytic Jacobians with numericalJacobian().
template <int N>
class ExtendedKalmanFilter : public GaussianEstimator<N> {
 public:
  template <class F, class JacobianF>
  Status predict(F&& f, JacobianF&& jacobian_f, const Mat<N, N>& Qd) {
    if (!this->initialized_) return Status::kNotInitialized;
    const Mat<N, N> Phi = jacobian_f(this->x_);
    Vec<N> next = f(this->x_);
    if (next.size() != this->x_.size()) return Status::kDimensionMismatch;
    if (!next.allFinite()) return Status::kNonFinite;
    const Status s = predictCovariance<N>(this->P_, Phi, Qd);
    if (!ok(s)) return s;
    this->x_ = std::move(next);
    return Status::kOk;
  }

  template <int M, class Hfun, class JacobianH>
  Status update(const Vec<M>& z, Hfun&& h, JacobianH&& jacobian_h, const Mat<M, M>& R,
                UpdateReport<M>* report = nullptr, double gate_nis = kNoGate) {
    if (!this->initialized_) return Status::kNotInitialized;
    if (!z.allFinite()) return Status::kNonFinite;
    const Vec<M> predicted = h(this->x_);
    if (predicted.size() != z.size()) return Status::kDimensionMismatch;
    const Mat<M, N> H = jacobian_h(this->x_);
    return this->template updateWithInnovation<M>(Vec<M>(z - predicted), H, R, report, gate_nis);
  }
};

/// Central-difference Jacobian of f at x: column j is (f(x + h e_j) - f(x - h e_j)) / 2h with
/// h = rel_step * max(1, |x_j|). Use it to check analytic Jacobians.
template <class F, class Derived>
MatX numericalJacobian(F&& f, const Eigen::MatrixBase<Derived>& x, double rel_step = 1e-6) {
  using Plain = typename Derived::PlainObject;
  Plain xp = x;
  const VecX f0 = f(xp);
  MatX J(f0.size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = rel_step * std::max(1.0, std::abs(x(j)));
    Plain a = x, b = x;
    a(j) += h;
    b(j) -= h;
    J.col(j) = (VecX(f(a)) - VecX(f(b))) / (2.0 * h);
  }
  return J;
}

}  // namespace fusion::estimation
