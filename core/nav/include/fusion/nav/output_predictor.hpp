#pragma once
// The current-time fused state (`nav_now`): the fused estimate is delayed (the master decides a
// grid time only once every local reached it), a vehicle's controller needs the state *now*, at
// IMU rate. The output predictor keeps the IMU samples of the last buffer_s; every fused estimate
// (stamped t_f, at or before the newest IMU sample) is re-propagated from t_f through the
// buffered samples to the newest one (InsTimeline: the sample interpolated at t_f, the same
// strapdown and error-state model as the filters, covariance included), and every new IMU sample
// advances that state by one step. PX4 EKF2's output predictor solves the same problem with a
// complementary filter on delta angles and velocities; the re-propagation here is exact to the
// filters' own model and gives the covariance as well.
//
// Smoothness: a new fused estimate moves the output by its correction (the re-propagated state
// minus the output it replaces). With smoothing_tau_s > 0 that step is not taken at once: the
// difference is kept as an offset that decays as exp(-dt / tau), and the offset's outer product
// is added to the covariance, so the output never claims more than it knows while it converges.
// Pure and single-threaded: the nav_now component calls it from its strand.

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "fusion/nav/federated.hpp"
#include "fusion/nav/ins_timeline.hpp"

namespace fusion::nav {

struct OutputPredictorConfig {
  InsEkfConfig ekf;              // IMU noise of the covariance propagation
  double buffer_s = 20.0;        // IMU history kept: the oldest fused estimate that can be used
  double smoothing_tau_s = 0.0;  // time constant of a correction's blend (0: step at once)
  double max_gap_s = 0.05;       // a longer IMU gap is crossed holding the previous sample
  // A longer IMU gap is not crossed at all: the output stops there and starts again from the
  // next fused estimate after it (the work one sample can cause is bounded: a stamp 10^6 s
  // ahead would otherwise be 10^8 propagation steps).
  double max_span_s = 1.0;
};

struct OutputPredictorCounters {
  uint64_t imu = 0, imu_out_of_order = 0, imu_gaps = 0;
  uint64_t imu_spans_refused = 0;  // gaps longer than max_span_s: the output restarted after them
  uint64_t fused_applied = 0, fused_pending = 0, fused_too_old = 0, fused_invalid = 0,
           fused_backwards = 0, propagation_failures = 0;
};

class OutputPredictor {
 public:
  enum class Take {
    kApplied,    // re-propagated to the newest IMU sample: the output follows it from now on
    kPending,    // stamped after the newest IMU sample: applied when the IMU reaches it
    kTooOld,     // before the oldest buffered IMU sample (raise buffer_s)
    kBackwards,  // not after the fused estimate already applied
    kInvalid,    // covariance not finite or not positive definite
  };

  explicit OutputPredictor(const OutputPredictorConfig& config);

  /// A fused estimate at e.t_ns.
  Take pushFused(const NavEstimate& e);
  /// The next IMU sample (raw, bias correction is the filter's). Returns true when there is an
  /// output at t_ns (a fused estimate was applied); false before, or for a sample not after the
  /// newest one (counted, dropped).
  bool pushImu(int64_t t_ns, const InertialSample& s);

  bool hasOutput() const { return ekf_.initialized(); }
  /// The current state at imuTime(): the propagated fused state plus the decaying offset, its
  /// covariance widened by the offset.
  NavEstimate output() const;
  int64_t imuTime() const { return buffer_.empty() ? 0 : buffer_.back().t; }
  /// Time of the fused estimate the output descends from.
  int64_t fusedTime() const { return fused_t_; }
  /// Size of the last correction (position, m): the step the output took, or will take through
  /// the blend.
  double lastCorrectionM() const { return last_correction_m_; }
  const OutputPredictorCounters& counters() const { return c_; }

 private:
  struct Stamped {
    int64_t t;
    InertialSample s;
  };
  bool apply(const NavEstimate& e);
  bool step(InsEkf& f, InsTimeline& tl, const Stamped& prev, const Stamped& next);
  NavEstimate stateOf(const InsEkf& f, int64_t t) const;

  OutputPredictorConfig config_;
  std::deque<Stamped> buffer_;
  InsEkf ekf_;
  InsTimeline timeline_;
  std::optional<NavEstimate> pending_;
  ErrorVector offset_ = ErrorVector::Zero();
  int64_t fused_t_ = 0;
  bool have_fused_ = false;
  double last_correction_m_ = 0;
  OutputPredictorCounters c_;
};

}  // namespace fusion::nav
