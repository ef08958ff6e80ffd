// The local filter rejoining a running vehicle from the master's fused estimate.
#include "fusion/ins/local_filter.hpp"
#include "local_filter_text.hpp"

namespace fusion::ins {

using namespace local_filter_text;  // NOLINT: the filter's message helpers

// Rejoining a running vehicle: until the filter is started, the sensor stream of the last
// rejoin_window_ns is kept; the first fused estimate of the master inside it starts the filter at
// its instant with the federated start (x_f, P_f / beta), and the kept samples after it are
// processed again. The grid times before the newest sample already had their "no estimate"
// markers: the filter publishes from the next one on.
void LocalFilter::keepForRejoin(const Sample& s) {
  rejoin_buf_.push_back(s);
  while (s.t_ns - rejoin_buf_.front().t_ns > config_.rejoin_window_ns)
    rejoin_buf_.pop_front();
}

void LocalFilter::fused(const nav::NavEstimate& e) {
  if (!rejoin_ || ekf_.initialized()) return;
  rejoin_fused_ = e;
  tryRejoin();
}

void LocalFilter::tryRejoin() {
  if (ekf_.initialized()) {  // aligned by itself meanwhile
    endRejoin();
    return;
  }
  const nav::NavEstimate& e = *rejoin_fused_;
  // The IMU samples around the fused instant: t_a <= t_f < t_b.
  const Sample *a = nullptr, *b = nullptr;
  for (const auto& s : rejoin_buf_) {
    if (s.kind != Sample::Kind::kImu) continue;
    if (s.t_ns > e.t_ns) {
      b = &s;
      break;
    }
    a = &s;
  }
  if (!b) return;  // the stream has not reached t_f yet: wait for it
  if (!a) {
    // The first ones may be for times before this process's stream began: expected. More than a
    // few: the master lags this filter's stream by more than rejoin_window_s.
    const int64_t n = ++counter(FilterCount::kRejoinFusedTooOld);
    const std::string what =
        "rejoining: the master's fused estimate for t = " + seconds(e.t_ns) +
        " s is older than the sensor stream kept (from t = " + seconds(rejoin_buf_.front().t_ns) +
        " s); waiting for a newer one";
    if (n == 1) host_.info(what);
    if (n == 5) host_.warn(what + " (the 5th: raise rejoin_window_s?)");
    rejoin_fused_.reset();
    return;
  }
  const int64_t t_b = b->t_ns;
  if (ekf_.reset(e.s, e.bg, e.ba, e.P / ekf_.beta()) != estimation::Status::kOk ||
      !tl_.startBetween(a->t_ns, a->imu, t_b, b->imu, e.t_ns)) {
    ++counter(FilterCount::kRejoinRefused);
    rejoin_fused_.reset();
    return;
  }
  ++counter(FilterCount::kRejoinedFromMaster);
  host_.info(str("started from the master's fused state at t = ", seconds(e.t_ns),
                 " s (rejoining the running vehicle: x = x_f, P = P_f / beta), catching up to t = ",
                 seconds(rejoin_buf_.back().t_ns), " s"));
  host_.clearProblem("not aligned");
  next_nhc_ = nav::gridCeil(e.t_ns + 1, config_.nhc_period_ns);
  // Again, in order: the aiding samples from t_f on, the IMU samples from t_b on (the one at t_b
  // first, which takes the state from t_f to it).
  std::deque<Sample> again;
  for (auto& s : rejoin_buf_)
    if (s.kind != Sample::Kind::kImu ? s.t_ns >= e.t_ns : s.t_ns >= t_b)
      again.push_back(std::move(s));
  endRejoin();
  inbox_.insert(inbox_.begin(), again.begin(), again.end());
  drain();
}

void LocalFilter::endRejoin() {
  rejoin_ = false;
  rejoin_fused_.reset();
  rejoin_buf_.clear();
  rejoin_buf_.shrink_to_fit();
}

}  // namespace fusion::ins
