#pragma once
// Result codes of the hot-path estimators and the exception type of configuration errors.
//
// Hot paths (predict, update, fuse) never throw: they return a Status and leave the filter state
// unchanged when the input is rejected. Configuration (configure(), constructors taking settings)
// throws ConfigError naming the parameter, the rule and the value.

#include <stdexcept>
#include <string>

namespace fusion::estimation {

enum class Status {
  kOk = 0,
  kNonFinite,            // an input contained NaN or infinity
  kNotPositiveDefinite,  // a covariance (or S = HPH' + R) failed its Cholesky factorization
  kDimensionMismatch,    // sizes of the inputs do not agree
  kRankDeficient,        // the problem does not determine all unknowns
  kRejectedByGate,       // the innovation failed the chi-square gate; state unchanged
  kNotInitialized,       // used before initialize()
  kNotConverged,         // an iteration did not converge within its limit
  kInconsistent,         // exact inputs that contradict each other
  kOutOfOrder,           // a call sequence that breaks the documented protocol
};

/// Short, stable, human-readable name of a status (for logs and health topics).
const char* toString(Status s) noexcept;

inline bool ok(Status s) noexcept {
  return s == Status::kOk;
}

/// Thrown by configuration and set-up code: names the parameter, the rule broken and the value.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(const std::string& parameter, const std::string& rule, const std::string& value)
      : std::invalid_argument(parameter + ": " + rule + " (got " + value + ")"),
        parameter_(parameter),
        rule_(rule),
        value_(value) {}
  const std::string& parameter() const noexcept { return parameter_; }
  const std::string& rule() const noexcept { return rule_; }
  const std::string& value() const noexcept { return value_; }

 private:
  std::string parameter_, rule_, value_;
};

}  // namespace fusion::estimation
