// The local filter and its master (fusion-reset mode): waiting at grid times, commands, a dead
// master.
#include "fusion/ins/local_filter.hpp"
#include "local_filter_text.hpp"

namespace fusion::ins {

using namespace local_filter_text;  // NOLINT: the filter's message helpers

// Fusion-reset mode: after publishing a master grid time the filter waits for the master's command
// for it, so a reset is applied at the instant it was computed for, and every later output
// contains it whatever the delivery timing. True: now waiting.
bool LocalFilter::waitForMaster(int64_t t) {
  const int64_t period = config_.master_period_ns;
  if (period == 0 || master_presumed_dead_ || t % period != 0) return false;
  early_.erase(early_.begin(), early_.lower_bound(t));  // for times already passed
  if (!early_.empty()) {
    // The master decided t (or later) before this filter published t. Its commands come in
    // order, one per grid time: the one for t is here, or none will come for t.
    if (early_.begin()->first == t) {
      const Command c = early_.begin()->second;
      early_.erase(early_.begin());
      applyCommand(c);
    } else {
      ++counter(FilterCount::kMasterCommandMissing);
    }
    return false;
  }
  awaiting_ = t;
  return true;
}

void LocalFilter::command(const Command& c) {
  const int64_t t = c.t_ns;
  if (master_presumed_dead_) {
    master_presumed_dead_ = false;
    host_.info("the master's commands are back (t = " + seconds(t) + " s)");
  }
  if (config_.master_period_ns == 0) {
    if (c.reset && ++counter(FilterCount::kResetRefusedNoFusionResetMaster) <= 5)
      host_.warn(str("reset from ", c.source, " for t = ", seconds(t),
                     " s refused: no integration_filter in fusion_reset mode lists this filter in "
                     "the launch file"));
    return;
  }
  if (t == awaiting_) {
    applyCommand(c);
    awaiting_ = kNone;
    drain();
    return;
  }
  if (ekf_.initialized() && t > tl_.stateTime()) {
    // The master decided t before this filter published it (it had taken this filter as dead):
    // kept for when the filter gets there, a bounded number of grid times ahead.
    early_[t] = c;
    if (early_.size() > kMaxEarlyCommands) {
      early_.erase(early_.begin());
      ++counter(FilterCount::kEarlyCommandsDropped);
    }
    if (awaiting_ != kNone) {  // a command for a later time: none is coming for awaiting_
      ++counter(FilterCount::kMasterCommandMissing);
      awaiting_ = kNone;
      drain();
    }
    return;
  }
  if (c.reset && awaiting_ == kNone && ekf_.initialized()) {
    ++counter(FilterCount::kResetRefusedNotAtItsTime);
    if (++late_logged_ <= 10)
      host_.warn(str("reset for t = ", seconds(t), " s refused: the filter is at t = ",
                     seconds(tl_.stateTime()), " s (it did not wait for that time)"));
  }
}

void LocalFilter::presumeMasterDead() {
  if (awaiting_ == kNone) return;
  master_presumed_dead_ = true;
  awaiting_ = kNone;
  drain();
}

// The master's command for the grid time this filter waits at (its state is exactly there): a
// fusion reset (x_f, and this filter's share of P_f: P_f / beta), or "none".
void LocalFilter::applyCommand(const Command& c) {
  if (!c.reset) return;
  if (!c.invalid.empty()) {
    if (++counter(FilterCount::kResetRejected) <= 5)
      host_.warn("fusion reset for t = " + seconds(c.t_ns) + " s refused: " + c.invalid +
                 " (counted as reset_rejected)");
    return;
  }
  const nav::NavEstimate& f = c.fused;
  recordBegin(c.t_ns);
  const auto st = ekf_.reset(f.s, f.bg, f.ba, f.P / ekf_.beta());
  recordEnd(c.t_ns, false);
  if (st == estimation::Status::kOk) {
    ++resets_;
    ++counter(FilterCount::kFusionResets);
  } else {
    ++counter(FilterCount::kResetRejected);
  }
}

}  // namespace fusion::ins
