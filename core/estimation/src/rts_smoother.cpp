#include "fusion/estimation/rts_smoother.hpp"

namespace fusion::estimation {

Status RtsSmoother::recordFiltered(const VecX& x, const MatX& P) {
  if (filtered_x_.size() != predicted_x_.size()) return Status::kOutOfOrder;
  if (P.rows() != x.size() || P.cols() != x.size() ||
      (!filtered_x_.empty() && x.size() != filtered_x_.front().size()))
    return Status::kDimensionMismatch;
  if (!x.allFinite() || !P.allFinite()) return Status::kNonFinite;
  filtered_x_.push_back(x);
  filtered_P_.push_back(P);
  return Status::kOk;
}

Status RtsSmoother::recordPrediction(const MatX& Phi, const VecX& x_pred, const MatX& P_pred) {
  if (filtered_x_.size() != predicted_x_.size() + 1) return Status::kOutOfOrder;
  const auto n = filtered_x_.front().size();
  if (Phi.rows() != n || Phi.cols() != n || x_pred.size() != n || P_pred.rows() != n ||
      P_pred.cols() != n)
    return Status::kDimensionMismatch;
  if (!Phi.allFinite() || !x_pred.allFinite() || !P_pred.allFinite()) return Status::kNonFinite;
  Phi_.push_back(Phi);
  predicted_x_.push_back(x_pred);
  predicted_P_.push_back(P_pred);
  return Status::kOk;
}

RtsSmoother::Smoothed RtsSmoother::smooth() const {
  Smoothed out;
  const std::size_t N = filtered_x_.size();
  if (N == 0 || predicted_x_.size() + 1 != N) {
    out.status = Status::kOutOfOrder;
    return out;
  }
  out.x.resize(N);
  out.P.resize(N);
  out.x[N - 1] = filtered_x_[N - 1];
  out.P[N - 1] = filtered_P_[N - 1];
  for (std::size_t k = N - 1; k-- > 0;) {
    Eigen::LLT<MatX> llt(predicted_P_[k]);
    if (llt.info() != Eigen::Success) {
      out = Smoothed{};
      out.status = Status::kNotPositiveDefinite;
      return out;
    }
    // C = P_k|k Phi' P_pred^-1  =>  C' = P_pred^-1 Phi P_k|k
    const MatX C = llt.solve(Phi_[k] * filtered_P_[k]).transpose();
    out.x[k] = filtered_x_[k] + C * (out.x[k + 1] - predicted_x_[k]);
    MatX P = filtered_P_[k] + C * (out.P[k + 1] - predicted_P_[k]) * C.transpose();
    out.P[k] = 0.5 * (P + P.transpose());
  }
  out.status = Status::kOk;
  return out;
}

void RtsSmoother::clear() {
  filtered_x_.clear();
  filtered_P_.clear();
  predicted_x_.clear();
  predicted_P_.clear();
  Phi_.clear();
}

}  // namespace fusion::estimation
