#pragma once
// Rauch-Tung-Striebel fixed-interval smoother over a stored forward pass (post-processing: the
// seed's "a smoother uses data both before and after any given time point").
//
// Record the forward pass in order: filtered(x_0|0, P_0|0), then for every step k -> k+1
// prediction(Phi_k, x_k+1|k, P_k+1|k) followed by filtered(x_k+1|k+1, P_k+1|k+1) (equal to the
// prediction when step k+1 had no measurement). smooth() then runs backwards:
//   C_k     = P_k|k Phi_k' P_k+1|k^-1          (a Cholesky solve, not an inverse)
//   x_k|N   = x_k|k + C_k (x_k+1|N - x_k+1|k)
//   P_k|N   = P_k|k + C_k (P_k+1|N - P_k+1|k) C_k'

#include <vector>

#include "fusion/estimation/types.hpp"

namespace fusion::estimation {

class RtsSmoother {
 public:
  struct Smoothed {
    Status status = Status::kNotInitialized;
    std::vector<VecX> x;  // x_k|N, k = 0..N
    std::vector<MatX> P;  // P_k|N
  };

  /// Records x_k|k, P_k|k. Out of order (two filtered in a row) -> kOutOfOrder.
  Status recordFiltered(const VecX& x, const MatX& P);
  /// Records Phi_k and x_k+1|k, P_k+1|k. Must follow recordFiltered().
  Status recordPrediction(const MatX& Phi, const VecX& x_pred, const MatX& P_pred);

  /// Smooths the recorded pass; the record must end with a filtered step.
  Smoothed smooth() const;

  std::size_t steps() const { return filtered_x_.size(); }
  void clear();

 private:
  std::vector<VecX> filtered_x_, predicted_x_;
  std::vector<MatX> filtered_P_, predicted_P_, Phi_;
};

}  // namespace fusion::estimation
