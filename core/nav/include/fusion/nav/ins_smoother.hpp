#pragma once
// Rauch-Tung-Striebel smoothing of the error-state INS EKF (the seed's post-processing: "a
// smoother gives more accurate results than a real-time filter, since more information is
// available"). The forward filter records, at every epoch where something happens (an update, a
// fusion reset, an output time), the estimate before and after it and the error-state
// transition Phi since the previous record (InsEkf::takeTransition). The backward pass:
//   C_k   = P+_k Phi_{k+1}' (P-_{k+1})^-1
//   x^s_k = x+_k (+) C_k (x^s_{k+1} (-) x-_{k+1})        (error-state difference, nav/federated)
//   P^s_k = P+_k + C_k (P^s_{k+1} - P-_{k+1}) C_k'
// starting from the last record's x+ and P+. Records go to a binary stream (writeRecord /
// readRecords): little-endian doubles, a magic line first.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "fusion/nav/federated.hpp"

namespace fusion::nav {

struct SmootherRecord {
  NavEstimate prior, posterior;  // before and after the epoch's updates (prior.t_ns = epoch)
  InsEkf::Cov phi = InsEkf::Cov::Identity();  // transition from the previous posterior
  bool output = false;                        // an output (publish) epoch
};

inline constexpr const char* kSmootherMagic = "fusion-rts-records 1\n";

void writeSmootherHeader(std::ostream& out);
void writeRecord(std::ostream& out, const SmootherRecord& r);
/// Throws std::runtime_error for a stream that is not a record file or is cut short.
std::vector<SmootherRecord> readRecords(std::istream& in, const std::string& name);

/// The smoothed estimate at every record (posterior times). kNotPositiveDefinite when a prior
/// covariance cannot be factored (the records are then corrupt), with nothing in *out.
estimation::Status smooth(const std::vector<SmootherRecord>& records,
                          std::vector<NavEstimate>* out);

}  // namespace fusion::nav
