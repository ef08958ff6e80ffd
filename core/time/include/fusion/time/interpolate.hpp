#pragma once
// Aligning a stream to other sample times (the seed: "if every sample is tagged with an accurate
// time, the samples can be aligned in time, for instance using interpolation").
//   vectors: linear, v(t) = v0 + (t - t0) / (t1 - t0) (v1 - v0)
//   attitude: spherical linear (slerp) on the shortest arc
// Times are int64 nanoseconds. Extrapolation is refused: a time outside [t0, t1] is an error
// the caller must handle (wait for the next sample, or drop), never a silent guess.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

namespace fusion::time {

/// Fraction of the way from t0 to t1 at t, in [0, 1]; nullopt when t is outside or t1 <= t0.
inline std::optional<double> fraction(int64_t t0, int64_t t1, int64_t t) {
  if (t1 <= t0 || t < t0 || t > t1) return std::nullopt;
  return static_cast<double>(t - t0) / static_cast<double>(t1 - t0);
}

template <typename Derived>
std::optional<typename Derived::PlainObject> interpolateLinear(int64_t t0,
                                                               const Eigen::MatrixBase<Derived>& v0,
                                                               int64_t t1,
                                                               const Eigen::MatrixBase<Derived>& v1,
                                                               int64_t t) {
  const auto f = fraction(t0, t1, t);
  if (!f) {
    if (t == t0 && t1 == t0) return v0.eval();
    return std::nullopt;
  }
  return (v0 + *f * (v1 - v0)).eval();
}

/// Slerp between two unit quaternions (either sign of q1 is taken on the shorter arc).
inline std::optional<Eigen::Quaterniond> interpolateAttitude(
    int64_t t0, const Eigen::Quaterniond& q0, int64_t t1, const Eigen::Quaterniond& q1, int64_t t) {
  const auto f = fraction(t0, t1, t);
  if (!f) {
    if (t == t0 && t1 == t0) return q0;
    return std::nullopt;
  }
  return q0.slerp(*f, q1).normalized();
}

}  // namespace fusion::time
