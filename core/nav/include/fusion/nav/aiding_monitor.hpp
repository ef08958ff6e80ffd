#pragma once
// Silent aiding: one aiding sensor of a filter, watched on the data clock. The sensor is silent
// when it has given no *accepted* update for longer than the timeout (no samples, or every one
// disturbed, frozen or gated out): the filter is dead reckoning and must say so once, and again
// when the sensor is back. The clock starts at the first check (the first aided IMU sample).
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

}  // namespace fusion::nav
