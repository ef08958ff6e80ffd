#pragma once
// One stream's time, moved only by samples consistent with it: no single sample, nor a few an
// attacker sends, can steer where a stream is (docs/DESIGN.md, "Time contract", item 6).
//
// A sample is *regular* when it is at most one step ahead of the stream's time: the step is
// `step_intervals` times the stream's typical interval between samples (learnt from its own
// regular samples: the longest recent interval, slowly forgotten), never less than
// `min_step_ns`; before three intervals are known, `first_step_ns`). A regular sample moves the
// stream's time.
//
// A sample further ahead is a *jump*: a receiver back after an outage, an IMU after a gap, or a
// corrupt or forged stamp. It is held, not used, and does not move the stream's time, until it is
// - corroborated: the vehicle's time (the caller's other streams, e.g. the synchronizer's other
//   sources) reached it, to within `max_lead_ns`: the stream really moved on. Then it and the
//   held samples after it are given back in time order, and the stream's time is the jump's;
// - refuted: a regular sample of the same stream came after it: the stream is still where it
//   was, so the jump was a bad stamp. It is refused (counted), and the regular sample is used as
//   if the jump had never come: a refused jump never makes the real samples "backwards";
// - or, when there is no vehicle time to corroborate with (a stream alone), confirmed by a chain
//   of at least `confirm_count` held samples, each one step from the one before, spanning
//   `confirm_span_ns` of sample time, with no regular sample in between.
// A stream alone refuses at once a stamp more than `max_future_ns` ahead of its time; beside
// other streams such a jump is held like any other (their lead over it depends, in a replay as
// fast as possible, on how the drivers race). A stream's first sample starts its time if it is
// within `max_future_ns` of the vehicle's. At most `max_held` samples are held (the oldest
// refused beyond that), so a flood of forged stamps costs bounded memory and no work downstream.
//
// For a stream from one writer every verdict is a function of the stream's own samples and of
// the vehicle time passed in; a legitimate jump is corroborated whatever the moment the vehicle
// time reaches it, so a data-paced replay gives the same output whatever the interleaving.
// Pure and single-threaded, like the merge that uses it (watermark_merge.hpp).

#include <algorithm>
#include <cstdint>
#include <deque>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace fusion::time {

struct StreamTimeConfig {
  int64_t min_step_ns = 1;      // the step's floor
  double step_intervals = 2.5;  // the step, in typical intervals of the stream
  // The step before any interval is known: the second sample of a stream teaches its rate (a
  // 30 s GNSS epoch as well as a 1 kHz IMU), so it is taken unless it is this far ahead.
  int64_t first_step_ns = 60'000'000'000;
  int64_t max_lead_ns = 0;  // a jump this far ahead of the vehicle's time is corroborated
  int64_t max_future_ns = std::numeric_limits<int64_t>::max();  // refused at once beyond this
  int64_t confirm_span_ns = 1'000'000'000;  // a chain this long confirms a jump (no vehicle time)
  std::size_t confirm_count = 5;            // and at least this many samples
  std::size_t max_held = 65536;             // jump samples held at most
};

/// What the stream time did with the samples so far.
struct StreamTimeCounters {
  uint64_t regular = 0;  // samples within a step of the stream's time
  uint64_t jumps = 0;    // jumps confirmed (the stream's time moved on)
  uint64_t refused = 0;  // jump samples refused: refuted, too far ahead, or beyond max_held
  uint64_t refuted = 0;  // of which a regular sample of the stream showed wrong
};

template <class T>
class StreamTime {
 public:
  static constexpr int64_t kUnknown = std::numeric_limits<int64_t>::min();
  struct Sample {
    int64_t t_ns;
    T value;
    bool pushed;  // the sample of this push() (false: one held before, released now)
  };
  enum class Verdict { kRegular, kHeld, kRefused };

  explicit StreamTime(StreamTimeConfig config = {}) : config_(config) {
    if (config_.min_step_ns <= 0 || !(config_.step_intervals > 0) || config_.first_step_ns <= 0 ||
        config_.max_lead_ns < 0 || config_.max_future_ns <= 0 || config_.confirm_span_ns < 0 ||
        config_.max_held == 0)
      throw std::invalid_argument(
          "stream time config: min_step_ns, step_intervals, first_step_ns, max_future_ns and "
          "max_held must be > 0; max_lead_ns and confirm_span_ns >= 0");
  }

  /// A sample at t_ns. `vehicle_ns`: the time the vehicle's other streams are at (kUnknown when
  /// there is none to corroborate with). Appends to `out`, in time order, the samples to use
  /// now: this one when regular, held ones whose jump was corroborated or confirmed.
  Verdict push(int64_t t_ns, T value, int64_t vehicle_ns, std::vector<Sample>& out) {
    corroborate(vehicle_ns, out);
    // A stream alone refuses at once what is far ahead of its own time (nothing could
    // corroborate it, and a burst could confirm it). Beside other streams a far jump is only
    // held: refusing it by the others' time would depend on how far they happen to be (in a
    // replay as fast as possible the drivers race each other by minutes of data).
    if (vehicle_ns == kUnknown && has_time_ && ahead(t_ns, time_ns_, config_.max_future_ns)) {
      ++c_.refused;
      return Verdict::kRefused;
    }
    const bool near_vehicle =
        vehicle_ns != kUnknown && !ahead(t_ns, vehicle_ns, config_.max_lead_ns);
    // A stream's first sample starts its time when it is within max_future_ns of the others'.
    const bool first_ok = vehicle_ns == kUnknown || !ahead(t_ns, vehicle_ns, config_.max_future_ns);
    if (has_time_ ? !ahead(t_ns, time_ns_, step()) : first_ok) {
      // The stream goes on from its own time: a jump held before it was a bad stamp. (A sample
      // behind the stream's time refutes nothing: old stamps must not keep a real jump out.)
      if (has_time_ && t_ns > time_ns_ && !held_.empty()) {
        c_.refused += held_.size();
        c_.refuted += held_.size();
        held_.clear();
      }
      advance(t_ns);
      ++c_.regular;
      out.push_back(Sample{t_ns, std::move(value), true});
      return Verdict::kRegular;
    }
    if (near_vehicle) {
      // A jump the other streams already reached (a receiver back after an outage while they
      // went on): the stream's new time. A held sample after it in time, sent before it, is not
      // of this stream's time line.
      for (auto it = held_.begin(); it != held_.end();)
        if (it->t_ns > t_ns) {
          ++c_.refused;
          it = held_.erase(it);
        } else {
          ++it;
        }
      held_.push_back(Sample{t_ns, std::move(value), true});
      confirm(vehicle_ns, out);
      return Verdict::kRegular;
    }
    held_.push_back(Sample{t_ns, std::move(value), true});
    if (held_.size() > config_.max_held) {
      held_.pop_front();
      ++c_.refused;
    }
    if (vehicle_ns == kUnknown && confirmChain(out)) return Verdict::kRegular;
    return Verdict::kHeld;
  }

  /// The vehicle's time moved: held samples it reached (to within max_lead_ns) are given back,
  /// and the stream's time moves on to them.
  void corroborate(int64_t vehicle_ns, std::vector<Sample>& out) {
    if (held_.empty() || vehicle_ns == kUnknown) return;
    for (const auto& h : held_)
      if (!ahead(h.t_ns, vehicle_ns, config_.max_lead_ns)) {
        confirm(vehicle_ns, out);
        return;
      }
  }

  /// The end of the stream (or of the run): held samples the vehicle's time reached are given
  /// back, the others refused.
  void end(int64_t vehicle_ns, std::vector<Sample>& out) {
    corroborate(vehicle_ns, out);
    c_.refused += held_.size();
    held_.clear();
  }

  bool hasTime() const { return has_time_; }
  /// The newest regular (or confirmed) sample time; meaningless before hasTime().
  int64_t time() const { return time_ns_; }
  /// The step allowance now: a sample further ahead of time() is a jump.
  int64_t step() const {
    if (intervals_ < 3) return std::max(config_.first_step_ns, config_.min_step_ns);
    const double s = config_.step_intervals * interval_ns_;
    return std::max(config_.min_step_ns,
                    s >= 9.2e18 ? std::numeric_limits<int64_t>::max() : static_cast<int64_t>(s));
  }
  std::size_t held() const { return held_.size(); }
  const StreamTimeCounters& counters() const { return c_; }

 private:
  // t more than `by` after ref, without overflow.
  static bool ahead(int64_t t, int64_t ref, int64_t by) {
    return t > ref &&
           static_cast<uint64_t>(t) - static_cast<uint64_t>(ref) > static_cast<uint64_t>(by);
  }

  void advance(int64_t t_ns) {
    if (has_time_ && t_ns > time_ns_) {
      const double d = static_cast<double>(t_ns - time_ns_);
      // The typical interval: the longest recent one (a slowly forgetting maximum, so jitter and
      // an occasional missing sample stay within a step), from regular steps only (a jump
      // teaches nothing about the rate).
      interval_ns_ = std::max(d, interval_ns_ - interval_ns_ / 64.0);
      ++intervals_;
    }
    if (!has_time_ || t_ns > time_ns_) time_ns_ = t_ns;
    has_time_ = true;
  }

  // The held samples the vehicle's time reached are the stream's new time (in time order); the
  // others stay held, or follow as regular samples once within a step of the new time.
  void confirm(int64_t vehicle_ns, std::vector<Sample>& out) {
    std::vector<Sample> now;
    for (auto it = held_.begin(); it != held_.end();)
      if (!ahead(it->t_ns, vehicle_ns, config_.max_lead_ns)) {
        now.push_back(std::move(*it));
        it = held_.erase(it);
      } else {
        ++it;
      }
    take(std::move(now), out);
  }

  // With no vehicle time: the newest run of held samples in ascending order (each within
  // first_step_ns of the one before: the stream may have changed its rate) confirms the jump once
  // it has confirm_count samples spanning confirm_span_ns; the held samples before it are refused.
  bool confirmChain(std::vector<Sample>& out) {
    std::size_t first = held_.size() - 1;
    while (first > 0 && held_[first - 1].t_ns < held_[first].t_ns &&
           !ahead(held_[first].t_ns, held_[first - 1].t_ns, config_.first_step_ns))
      --first;
    const std::size_t n = held_.size() - first;
    if (n < config_.confirm_count ||
        held_.back().t_ns - held_[first].t_ns < config_.confirm_span_ns)
      return false;
    c_.refused += first;
    std::vector<Sample> now(std::make_move_iterator(held_.begin() + static_cast<long>(first)),
                            std::make_move_iterator(held_.end()));
    held_.clear();
    take(std::move(now), out);
    return true;
  }

  void take(std::vector<Sample> now, std::vector<Sample>& out) {
    if (now.empty()) return;
    std::stable_sort(now.begin(), now.end(),
                     [](const Sample& a, const Sample& b) { return a.t_ns < b.t_ns; });
    if (has_time_) {
      ++c_.jumps;
      // The interval across the jump is not a rate: the learning starts again after it.
      has_time_ = false;
      interval_ns_ = 0;
      intervals_ = 0;
    }
    for (auto& s : now) {
      advance(s.t_ns);
      ++c_.regular;
      out.push_back(std::move(s));
    }
    for (bool more = true; more;) {
      more = false;
      for (auto it = held_.begin(); it != held_.end(); ++it)
        if (!ahead(it->t_ns, time_ns_, step()) && it->t_ns > time_ns_) {
          advance(it->t_ns);
          ++c_.regular;
          out.push_back(std::move(*it));
          held_.erase(it);
          more = true;
          break;
        }
    }
  }

  StreamTimeConfig config_;
  bool has_time_ = false;
  int64_t time_ns_ = 0;
  double interval_ns_ = 0;  // typical interval between regular samples (0: unknown)
  int intervals_ = 0;       // regular intervals seen (the step is learnt from the third on)
  std::deque<Sample> held_;
  StreamTimeCounters c_;
};

}  // namespace fusion::time
