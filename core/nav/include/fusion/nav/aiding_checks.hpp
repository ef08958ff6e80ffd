#pragma once
// The aiding checks of a filter that are not a measurement's own gate.
//
// Silent aiding (AidingMonitor): one aiding sensor of a filter, watched on the data clock. The
// sensor is silent when it has given no *accepted* update for longer than the timeout (no samples,
// or every one disturbed, frozen or gated out): the filter is dead reckoning and must say so once,
// and again when the sensor is back. The clock starts at the first check (the first aided IMU
// sample).
#include <array>
#include <cstdint>

namespace fusion::nav {

class AidingMonitor {
 public:
  explicit AidingMonitor(int64_t timeout_ns = 2'000'000'000) : timeout_ns_(timeout_ns) {}

  /// At data time t (every IMU sample): true once, when the sensor turns silent at t.
  bool check(int64_t t_ns) {
    if (silent_) return false;
    if (last_ns_ < 0) last_ns_ = t_ns;
    if (t_ns - last_ns_ <= timeout_ns_) return false;
    silent_ = true;
    return true;
  }
  /// An accepted update at t: true when it ends a silence (which began at lastHeardNs(), read
  /// before this call).
  bool heard(int64_t t_ns) {
    const bool back = silent_;
    silent_ = false;
    last_ns_ = t_ns;
    return back;
  }
  bool silent() const { return silent_; }
  /// The last accepted update, or the first check; -1 before either.
  int64_t lastHeardNs() const { return last_ns_; }

 private:
  int64_t timeout_ns_;
  int64_t last_ns_ = -1;
  bool silent_ = false;
};

/// A frozen receiver (FrozenFixCheck): the very same position as the previous fix, bit for bit,
/// while the filter says the vehicle moves faster than min_speed_mps: a receiver repeating its
/// last solution, which would pin a moving filter to one place.
class FrozenFixCheck {
 public:
  explicit FrozenFixCheck(double min_speed_mps = 0.5) : min_speed_(min_speed_mps) {}
  /// One fix (lat, lon in deg, height in m, as received) and the filter's speed now: true when
  /// frozen. Every fix becomes the previous one.
  bool frozen(double lat_deg, double lon_deg, double h_m, double filter_speed_mps) {
    const bool same = have_last_ && lat_deg == last_[0] && lon_deg == last_[1] && h_m == last_[2];
    last_ = {lat_deg, lon_deg, h_m};
    have_last_ = true;
    return same && filter_speed_mps > min_speed_;
  }

 private:
  double min_speed_;
  bool have_last_ = false;
  std::array<double, 3> last_{};
};

}  // namespace fusion::nav
