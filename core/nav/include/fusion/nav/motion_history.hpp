#pragma once
// The velocity change the strapdown integrated over a recent span: what a measurement of the
// velocity some time ago needs to be moved to now. A receiver that reports, with the stamp t, the
// velocity of t - d (its own velocity filter lags its positions) is fused at t as
//   v_meas + (v_hat(t) - v_hat(t - d)),
// where the difference is the INS's own propagation over [t - d, t] only: the corrections of the
// updates in between are not motion and are left out (they would be counted twice). Over the
// tenth of a second of such a lag the INS's acceleration error (0.1 m/s^2 of a 0.6 deg tilt
// error) moves the velocity by 1 cm/s, well below a receiver's velocity noise.
//
// Kept as cumulative sums of the predicted increments, stamped, over a bounded window; between
// two stamps linearly interpolated. Pure: no I/O.

#include <cstdint>
#include <deque>
#include <optional>

#include "fusion/nav/rotation.hpp"

namespace fusion::nav {

class MotionHistory {
 public:
  /// Keeps at least window_ns of history (older entries are dropped as new ones come).
  explicit MotionHistory(int64_t window_ns) : window_ns_(window_ns) {}

  /// The propagation reached t_ns, having changed the velocity by dv_n (NED, m/s) since the
  /// previous call. t_ns must not go backwards (an equal stamp adds to the last entry).
  void add(int64_t t_ns, const Vec3& dv_n);
  /// Drops everything (the filter re-started, a reset from elsewhere).
  void clear() { h_.clear(); }

  /// The velocity the propagation added from from_ns to to_ns (from <= to), or nothing when
  /// from_ns is before the oldest entry or to_ns after the newest.
  std::optional<Vec3> velocityChange(int64_t from_ns, int64_t to_ns) const;

  int64_t window() const { return window_ns_; }

 private:
  struct Entry {
    int64_t t_ns;
    Vec3 sum;
  };
  std::optional<Vec3> at(int64_t t_ns) const;
  int64_t window_ns_;
  std::deque<Entry> h_;
};

}  // namespace fusion::nav
