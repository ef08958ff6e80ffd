#include "fusion/nav/output_predictor.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace fusion::nav {

OutputPredictor::OutputPredictor(const OutputPredictorConfig& config)
    : config_(config), ekf_(config.ekf) {
  if (!(config_.buffer_s > 0) || !(config_.smoothing_tau_s >= 0) || !(config_.max_gap_s > 0) ||
      !(config_.max_span_s >= config_.max_gap_s))
    throw std::invalid_argument(
        "output predictor: buffer_s and max_gap_s must be > 0, smoothing_tau_s >= 0, max_span_s "
        ">= max_gap_s");
}

NavEstimate OutputPredictor::stateOf(const InsEkf& f, int64_t t) const {
  NavEstimate e;
  e.t_ns = t;
  e.s = f.state();
  e.bg = f.gyroBias();
  e.ba = f.accelBias();
  e.P = f.covariance();
  return e;
}

// Propagates f to next.t (its timeline is inside [prev.t, next.t)); a longer interval than
// max_gap_s is crossed holding prev's sample.
bool OutputPredictor::step(InsEkf& f, InsTimeline& tl, const Stamped& prev, const Stamped& next) {
  const bool gap = static_cast<double>(next.t - prev.t) * 1e-9 > config_.max_gap_s;
  if (!tl.pushImu(next.t, next.s, gap)) return false;
  if (tl.propagate(f, next.t) != Status::kOk) {
    ++c_.propagation_failures;
    return false;
  }
  return true;
}

bool OutputPredictor::apply(const NavEstimate& e) {
  // The interval [a, b] of the buffer that holds e.t_ns (a.t <= t < b.t, or t == the newest).
  std::size_t b = 0;
  while (b < buffer_.size() && buffer_[b].t <= e.t_ns)
    ++b;
  InsEkf f(config_.ekf);
  if (f.reset(e.s, e.bg, e.ba, e.P) != Status::kOk) {
    ++c_.fused_invalid;
    return false;
  }
  InsTimeline tl;
  const Stamped& a = buffer_[b - 1];
  if (b < buffer_.size()) {
    // The sample at t_f, interpolated inside [a, b] (held across a gap, as the filters do).
    InsTimeline probe;
    probe.start(a.t, a.s);
    const bool gap = static_cast<double>(buffer_[b].t - a.t) * 1e-9 > config_.max_gap_s;
    probe.pushImu(buffer_[b].t, buffer_[b].s, gap);
    tl.start(e.t_ns, probe.sampleAt(e.t_ns));
  } else {
    tl.start(e.t_ns, a.s);
  }
  Stamped prev = a;  // a gap is judged on the whole IMU interval
  for (std::size_t i = b; i < buffer_.size(); ++i) {
    if (!step(f, tl, prev, buffer_[i])) return false;
    prev = buffer_[i];
  }
  // The output it replaces, at the same time, against the new state: the correction.
  const NavEstimate next = stateOf(f, imuTime());
  if (have_fused_ && ekf_.initialized()) {
    NavEstimate old = output();
    old.bg = next.bg;  // the offset blends position, velocity and attitude only
    old.ba = next.ba;
    const ErrorVector d = errorDifference(old, next);
    last_correction_m_ = d.head<3>().norm();
    offset_ = config_.smoothing_tau_s > 0 ? d : ErrorVector::Zero();
  } else {
    offset_.setZero();
    last_correction_m_ = 0;
  }
  ekf_ = f;
  timeline_ = tl;
  fused_t_ = e.t_ns;
  have_fused_ = true;
  ++c_.fused_applied;
  return true;
}

OutputPredictor::Take OutputPredictor::pushFused(const NavEstimate& e) {
  if (!e.P.allFinite() || Eigen::LLT<InsEkf::Cov>(e.P).info() != Eigen::Success) {
    ++c_.fused_invalid;
    return Take::kInvalid;
  }
  if (have_fused_ && e.t_ns <= fused_t_) {
    ++c_.fused_backwards;
    return Take::kBackwards;
  }
  if (buffer_.empty() || e.t_ns > imuTime()) {
    if (!pending_ || e.t_ns > pending_->t_ns) pending_ = e;  // the newest one is all that counts
    ++c_.fused_pending;
    return Take::kPending;
  }
  if (e.t_ns < buffer_.front().t) {
    ++c_.fused_too_old;
    return Take::kTooOld;
  }
  return apply(e) ? Take::kApplied : Take::kInvalid;
}

bool OutputPredictor::pushImu(int64_t t, const InertialSample& s) {
  if (!buffer_.empty() && t <= buffer_.back().t) {
    ++c_.imu_out_of_order;
    return false;
  }
  ++c_.imu;
  const Stamped next{t, s};
  if (!buffer_.empty() && static_cast<double>(t - buffer_.back().t) * 1e-9 > config_.max_span_s) {
    // Not crossed: what was buffered and propagated ends here; a fused estimate after the gap
    // starts the output again.
    ++c_.imu_spans_refused;
    buffer_.clear();
    ekf_ = InsEkf(config_.ekf);
    timeline_ = InsTimeline();
    offset_.setZero();
    if (pending_ && pending_->t_ns < t) pending_.reset();
  }
  if (!buffer_.empty()) {
    const Stamped prev = buffer_.back();
    if (static_cast<double>(t - prev.t) * 1e-9 > config_.max_gap_s) ++c_.imu_gaps;
    if (ekf_.initialized() && timeline_.stateTime() == prev.t) {
      step(ekf_, timeline_, prev, next);
      if (config_.smoothing_tau_s > 0)
        offset_ *= std::exp(-static_cast<double>(t - prev.t) * 1e-9 / config_.smoothing_tau_s);
    }
  }
  buffer_.push_back(next);
  const int64_t keep = static_cast<int64_t>(config_.buffer_s * 1e9);
  while (buffer_.size() > 2 && buffer_.front().t < t - keep)
    buffer_.pop_front();
  if (pending_ && pending_->t_ns <= t) {
    const NavEstimate e = *pending_;
    pending_.reset();
    if (e.t_ns < buffer_.front().t)
      ++c_.fused_too_old;
    else if (!have_fused_ || e.t_ns > fused_t_)
      apply(e);
  }
  return ekf_.initialized() && timeline_.stateTime() == t;
}

NavEstimate OutputPredictor::output() const {
  NavEstimate e = stateOf(ekf_, imuTime());
  if (offset_.isZero(0)) return e;
  NavEstimate o = applyError(e, offset_);
  o.P += offset_ * offset_.transpose();
  return o;
}

}  // namespace fusion::nav
