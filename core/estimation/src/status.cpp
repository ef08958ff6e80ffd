#include "fusion/estimation/status.hpp"

namespace fusion::estimation {

const char* toString(Status s) noexcept {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kNonFinite:
      return "non-finite input";
    case Status::kNotPositiveDefinite:
      return "covariance not symmetric positive definite";
    case Status::kDimensionMismatch:
      return "dimension mismatch";
    case Status::kRankDeficient:
      return "rank deficient";
    case Status::kRejectedByGate:
      return "rejected by chi-square gate";
    case Status::kNotInitialized:
      return "not initialized";
    case Status::kNotConverged:
      return "did not converge";
    case Status::kInconsistent:
      return "inconsistent exact inputs";
    case Status::kOutOfOrder:
      return "call out of order";
  }
  return "unknown status";
}

}  // namespace fusion::estimation
