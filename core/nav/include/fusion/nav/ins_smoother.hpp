#pragma once
// Rauch-Tung-Striebel smoothing of the error-state INS EKF (the seed's post-processing: "a
// smoother gives more accurate results than a real-time filter, since more information is
// available"). The forward filter records, at every epoch where something happens (an update, a
// fusion reset, an output time), the estimate before and after it and the error-state
// transition Phi since the previous record (InsEkf::takeTransition). The backward pass:
//   C_k   = P+_k Phi_{k+1}' (P-_{k+1})^-1
//   x^s_k = x+_k (+) C_k (x^s_{k+1} (-) x-_{k+1})        (error-state difference, nav/federated)
//   P^s_k = P+_k + C_k (P^s_{k+1} - P-_{k+1}) C_k'
// starting from the last record's x+ and P+. The records' file is fusion::runlog's
// (runlog/smoother.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "fusion/nav/federated.hpp"

namespace fusion::nav {

struct SmootherRecord {
  NavEstimate prior, posterior;  // before and after the epoch's updates (prior.t_ns = epoch)
  InsEkf::Cov phi = InsEkf::Cov::Identity();  // transition from the previous posterior
  bool output = false;                        // an output (publish) epoch
};

/// The smoothed estimate at every record (posterior times). kNotPositiveDefinite when a prior
/// covariance cannot be factored (the records are then corrupt), with nothing in *out.
estimation::Status smooth(const std::vector<SmootherRecord>& records,
                          std::vector<NavEstimate>* out);

}  // namespace fusion::nav
