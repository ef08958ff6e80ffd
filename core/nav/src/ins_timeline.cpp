#include "fusion/nav/ins_timeline.hpp"

namespace fusion::nav {

void InsTimeline::start(int64_t t_ns, const InertialSample& s) {
  started_ = true;
  hold_ = false;
  t_prev_ = t_imu_ = t_state_ = t_ns;
  s_prev_ = s_imu_ = s_state_ = s;
}

bool InsTimeline::startBetween(int64_t t_a, const InertialSample& s_a, int64_t t_b,
                               const InertialSample& s_b, int64_t t_ns) {
  if (!(t_a <= t_ns && t_ns <= t_b && t_a < t_b)) return false;
  started_ = true;
  hold_ = false;
  t_prev_ = t_a;
  s_prev_ = s_a;
  t_imu_ = t_b;
  s_imu_ = s_b;
  t_state_ = t_ns;
  s_state_ = sampleAt(t_ns);
  return true;
}

bool InsTimeline::pushImu(int64_t t_ns, const InertialSample& s, bool hold_previous) {
  if (!started_ || t_ns <= t_imu_ || t_state_ != t_imu_) return false;
  t_prev_ = t_imu_;
  s_prev_ = s_imu_;
  t_imu_ = t_ns;
  s_imu_ = s;
  hold_ = hold_previous;
  return true;
}

InertialSample InsTimeline::sampleAt(int64_t t) const {
  if (hold_ || t_imu_ == t_prev_ || t <= t_prev_) return s_prev_;
  if (t >= t_imu_) return s_imu_;
  const double f = static_cast<double>(t - t_prev_) / static_cast<double>(t_imu_ - t_prev_);
  return {s_prev_.w_ib_b + f * (s_imu_.w_ib_b - s_prev_.w_ib_b),
          s_prev_.f_b + f * (s_imu_.f_b - s_prev_.f_b)};
}

Status InsTimeline::propagate(InsEkf& f, int64_t t) {
  if (!started_ || t < t_state_ || t > t_imu_) return Status::kOutOfOrder;
  while (t_state_ < t) {
    const int64_t next = std::min(t, t_state_ + kMaxStepNs);
    const InertialSample s = sampleAt(next);
    const Status st = f.predict(s_state_, s, static_cast<double>(next - t_state_) * 1e-9);
    // A failed step still moves the clock on: the filter's state stays where it was (predict
    // changes nothing on failure) and the caller counts it; the events keep their times.
    t_state_ = next;
    s_state_ = s;
    if (st != Status::kOk) return st;
  }
  return Status::kOk;
}

}  // namespace fusion::nav
