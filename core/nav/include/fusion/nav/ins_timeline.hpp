#pragma once
// The time contract of an aided INS (docs/DESIGN.md, "Time contract"): the filter's state is held
// at an exact instant, anywhere between two IMU samples, so every measurement is fused at its own
// stamp and every estimate is published at an exact grid time, whatever the IMU's rate, phase or
// jitter.
//
// The IMU gives point samples. Between two samples (t_a, s_a) and (t_b, s_b) the rate and the
// specific force are linear in time -- the model strapdownStep() integrates -- so a propagation
// t_a -> t_m -> t_b with the sample interpolated at t_m is the same motion as one step t_a -> t_b,
// up to the integration's O(dt^3) per step. A measurement stamped anywhere inside the interval is
// therefore fused at the state of its own instant: moving its stamp inside an interval moves the
// estimate by what the shift means physically, not by a whole IMU period.
//
// Use: pushImu() the newest sample (the end of the interval), then propagate() the filter to each
// event's time in order (measurements, grid times), then to imuTime(); only then the next sample.

#include <cstdint>

#include "fusion/nav/ins_ekf.hpp"

namespace fusion::nav {

/// The first multiple of period_ns at or after t_ns (t_ns >= 0): the next time of an exact grid.
inline int64_t gridCeil(int64_t t_ns, int64_t period_ns) {
  const int64_t q = t_ns / period_ns, r = t_ns % period_ns;
  return (r > 0 ? q + 1 : q) * period_ns;
}

class InsTimeline {
 public:
  /// Propagation steps are at most this long (a gap bridged with a held sample is integrated in
  /// such steps).
  static constexpr int64_t kMaxStepNs = 10'000'000;

  /// The filter's state is for t_ns, where the IMU read s.
  void start(int64_t t_ns, const InertialSample& s);
  /// The filter's state is for t_ns, between the IMU samples (t_a, s_a) and (t_b, s_b),
  /// t_a <= t_ns <= t_b: a state that came from elsewhere (a local rejoining from the master's
  /// fused state). Propagating on to t_b is then the same as for a timeline that had reached
  /// t_ns itself. False, and nothing changes, unless t_a <= t_ns <= t_b and t_a < t_b.
  bool startBetween(int64_t t_a, const InertialSample& s_a, int64_t t_b, const InertialSample& s_b,
                    int64_t t_ns);
  bool started() const { return started_; }

  /// The next IMU sample. hold_previous: a gap in the IMU stream, crossed with the previous sample
  /// held (s itself begins the interval after). False, and nothing changes, unless t_ns >
  /// imuTime() and the state has reached imuTime().
  bool pushImu(int64_t t_ns, const InertialSample& s, bool hold_previous = false);

  /// Propagates f from stateTime() to t_ns, stateTime() <= t_ns <= imuTime(); kOutOfOrder
  /// outside that span (nothing changes), else predict()'s status.
  Status propagate(InsEkf& f, int64_t t_ns);

  int64_t stateTime() const { return t_state_; }
  int64_t imuTime() const { return t_imu_; }
  /// The IMU sample at t in [previous sample's time, imuTime()], linearly interpolated.
  InertialSample sampleAt(int64_t t_ns) const;

 private:
  bool started_ = false, hold_ = false;
  int64_t t_prev_ = 0, t_imu_ = 0, t_state_ = 0;
  InertialSample s_prev_, s_imu_, s_state_;
};

}  // namespace fusion::nav
