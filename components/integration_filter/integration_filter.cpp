// integration_filter: the federated master, a thin adapter around core/nav FederatedMaster. At
// its own rate (an exact sample-time grid) it fuses the local filters' NavStates in information
// form over the locals that have an estimate and are consistent:
//   P_f^-1 = sum P_i^-1,  x_f = x_ref (+) P_f sum P_i^-1 (x_i (-) x_ref),
// tests each local against the fused estimate (chi-square on position, velocity, attitude),
// isolates a local that fails and re-admits it after it recovers, and in fusion-reset mode sends
// x_f and P_f back for that grid time (each local keeps P_f / beta_i), or "none" when it did not
// fuse, so locals waiting at that time go on. Every decision is a function of the locals'
// streams (docs/DESIGN.md, "Time contract"); the wall clock only finds a dead local process.
#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <set>

#include "../common/nav_state.hpp"
#include "fusion/estimation/status.hpp"
#include "fusion/nav/federated_master.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "integration_filter_spec.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;

class IntegrationFilter : public runtime::Component {
 public:
  static ComponentSpec describe() { return integration_filter::describe(); }

  void configure() override {
    const auto& p = params();
    const nav::FederatedMasterConfig c = integration_filter::masterConfig(p);
    master_.emplace(c);
    names_ = c.locals;
    last_heard_.assign(names_.size(), Clock::time_point{});
    waiting_since_.assign(names_.size(), Clock::time_point{});
    unused_warned_.assign(names_.size(), false);
    for (std::size_t i = 0; i < names_.size(); ++i) {
      const runtime::TopicBinding* b = launchConfig().components.at(names_[i]).topic("nav");
      topics_.push_back(b->topic);
      subscribeTopic<msg::NavState>(b->topic, b->qos,
                                    [this, i](const msg::NavState& m) { onLocal(i, m); });
    }
    dead_after_s_ = p.getDouble("dead_after_s");
    unused_ns_ = std::llround(p.getDouble("unused_warning_s") * 1e9);
    fusion_reset_ = p.getString("mode") == "fusion_reset";
    nav_ = advertise<msg::NavState>("nav");
    health_ = advertise<msg::FilterHealth>("health");
    reset_ = advertise<msg::FusionCommand>("reset");
    every(0.1, [this] { checkDead(); });
  }

  // End-of-run verdicts: a master that never fused, a local that was never fused.
  void start() override { ran_ = true; }
  // A grid time that waits for a local while another is past it: decided when the local's state
  // comes, or when the wall-clock bound dead_after_s takes it as dead.
  bool settled() const override { return settled_.load(std::memory_order_relaxed); }
  void stop() override {
    // Verdicts only for a run that ran: not when the node's start failed (a configuration error).
    if (!ran_) return;
    if (master_->fusions() == 0) {
      setProblem("never fused", "never fused: " + std::to_string(master_->decisions()) +
                                    " grid time(s) decided, none with an estimate to fuse" +
                                    (master_->decisions() ? " (last: " + last_detail_ + ")" : ""));
      return;
    }
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (master_->timesUsed(i) == 0)
        setProblem("never fused " + names_[i],
                   names_[i] + " was never fused: " + master_->lastWhy(i));
  }

 private:
  using Clock = std::chrono::steady_clock;

  void onLocal(std::size_t k, const msg::NavState& m) {
    nav::LocalSample s;
    s.t_ns = m.header().stamp_ns();
    s.seq = m.header().seq();
    s.recentred = m.recentred_counter();
    s.has_estimate = m.status() == 0;
    if (s.has_estimate && !readNavState(m, &s.estimate)) {
      ++counter("rejected_invalid_state");
      s.has_estimate = false;  // still progress of that stream: no usable estimate at its stamp
    }
    last_heard_[k] = Clock::now();
    if (master_->dead(k)) {
      log().warn(names_[k], " is sending again (t = ", std::to_string(s.t_ns * 1e-9),
                 " s) after it was taken as dead");
      ++counter("locals_back");
    }
    using Take = nav::FederatedMaster::Take;
    const Take r = master_->push(k, s);
    if (r == Take::kLate) ++counter("late_states");
    if (r == Take::kBackwards) ++counter("backwards_states");
    publishDecisions();
  }

  // A dead process: its NavState writer lost DDS liveliness, or is gone (no writer matched).
  void onTopicEvent(const std::string& role, const runtime::TopicEvent& e) override {
    Component::onTopicEvent(role, e);
    using K = runtime::TopicEvent::Kind;
    const bool lost = e.kind == K::kLivelinessLost || (e.kind == K::kUnmatched && e.total == 0);
    if (!lost) return;
    for (std::size_t i = 0; i < topics_.size(); ++i)
      if (role == topics_[i] && !master_->dead(i)) {
        if (e.kind == K::kUnmatched)
          markGone(i);
        else
          markDead(i, "its process lost DDS liveliness");
        publishDecisions();
      }
  }

  // The wall-clock bound of a hung process: nothing from a local for dead_after_s while the
  // master waits on it (counted from when the waiting began, not from the start).
  void checkDead() {
    const auto now = Clock::now();
    // Checked every 0.1 s: a longer gap means the master itself did not run (its process was
    // stopped or starved), and the locals' silence over that gap says nothing about them (found
    // by tests/system/network_faults.sh: after a 5 s SIGSTOP the master took a healthy local as
    // dead before its queued states were read). Their clocks start again from now.
    if (last_check_ != Clock::time_point{}) {
      const double gap = std::chrono::duration<double>(now - last_check_).count();
      if (gap > 1.0) {
        ++counter("master_paused");
        log().warn("the master did not run for ", gap,
                   " s of wall time (its process stopped or starved): the locals' silence in "
                   "that time is not held against them");
        for (std::size_t i = 0; i < names_.size(); ++i) {
          if (last_heard_[i] != Clock::time_point{}) last_heard_[i] = now;
          if (waiting_since_[i] != Clock::time_point{}) waiting_since_[i] = now;
        }
      }
    }
    last_check_ = now;
    bool changed = false;
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (!master_->waitingFor(i)) {
        waiting_since_[i] = Clock::time_point{};
        continue;
      }
      if (waiting_since_[i] == Clock::time_point{}) waiting_since_[i] = now;
      const auto since = std::max(last_heard_[i], waiting_since_[i]);
      const double quiet = std::chrono::duration<double>(now - since).count();
      if (quiet < dead_after_s_) continue;
      markDead(i, "nothing received for " + std::to_string(quiet) +
                      " s of wall time while the master waited on it");
      changed = true;
    }
    if (changed) publishDecisions();
  }
  void markDead(std::size_t i, const std::string& why) {
    master_->setDead(i, true, why);
    ++counter("locals_dead");
    log().warn(names_[i], " taken as dead: ", why, "; fusing without it until it sends again");
  }
  // A local's NavState writer is gone: its stream ended (the end of the data travelling down
  // the vehicle) or its process did. Not waited for from now on; a warning only once a grid time
  // is decided without it (publish): at the end of the data none is.
  void markGone(std::size_t i) {
    master_->setDead(i, true, "its NavState writer is gone (its stream or its process ended)");
    gone_unreported_.insert(i);
    log().info(names_[i],
               "'s NavState writer is gone (its stream or its process ended): not waited for");
  }

  void publishDecisions() {
    for (const auto& d : master_->decide())
      publish(d);
    bool waiting = false;
    for (std::size_t i = 0; i < master_->size(); ++i)
      waiting = waiting || master_->waitingFor(i);
    settled_.store(!waiting, std::memory_order_relaxed);
  }

  void publish(const nav::MasterDecision& d) {
    for (const std::size_t i : gone_unreported_)
      if (master_->dead(i)) {
        ++counter("locals_dead");
        log().warn(names_[i],
                   " taken as dead: its NavState writer is gone (its process ended, "
                   "or its stream did before the others'); fusing without it from t = ",
                   d.t_ns * 1e-9, " s until it sends again");
      }
    gone_unreported_.clear();
    for (const auto& e : d.events) {
      log().warn(e);
      if (e.rfind("isolated", 0) == 0) ++counter("isolations");
      if (e.rfind("re-admitted", 0) == 0) ++counter("readmissions");
      if (e.find("restarted") != std::string::npos) ++counter("restarts_seen");
      if (e.find("re-centring") != std::string::npos) ++counter("blamed_after_recentring");
    }
    last_detail_ = d.detail;
    if (d.fused) {
      msg::NavState out;
      fillNavState(out, d.t_ns, name(), resets_, d.estimate.s, d.estimate.bg, d.estimate.ba,
                   d.estimate.P);
      nav_.publish(out);
      ++counter("fused");
      if (first_fused_ == INT64_MIN) first_fused_ = d.t_ns;
      warnUnused(d);
    } else {
      // A decided grid time without an estimate: a "no estimate" marker, so that a consumer
      // (nav_now) knows from the stream alone that none will come for it.
      msg::NavState out;
      fillNoEstimate(out, d.t_ns, name());
      nav_.publish(out);
      ++counter(d.detail.rfind("fusion failed", 0) == 0 ? "fusion_failed"
                                                        : "fusion_skipped_no_local");
    }
    msg::FilterHealth h;
    h.header().stamp_ns(d.t_ns);
    h.instance(name());
    uint64_t isolated = 0;
    for (const auto& v : d.locals)
      isolated += v.isolated;
    h.status(static_cast<uint8_t>(d.status));
    h.nis(NAN);
    h.nis_dof(9);
    h.last_accepted(d.fused);
    h.accepted(static_cast<uint64_t>(counter("fused")));
    h.rejected(static_cast<uint64_t>(counter("fusion_skipped_no_local")));
    h.isolated(isolated);
    h.detail(d.detail);
    h.cpu_s(cpuSeconds());
    health_.publish(h);
    if (!fusion_reset_) return;
    // Fusion-reset mode: one command for every decided grid time, so that every local waiting at
    // that time goes on: the reset (mode 1), or none (mode 0).
    msg::FusionCommand c;
    if (d.fused)
      fillFusionReset(c, d.t_ns, ++resets_, d.estimate);
    else
      fillNoReset(c, d.t_ns, resets_);
    reset_.publish(c);
  }

  // A local left out for unused_warning_s of data time while others are fused: said once per
  // episode, with the reason.
  void warnUnused(const nav::MasterDecision& d) {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (d.locals[i].used) {
        if (unused_warned_[i])
          log().info(names_[i], " fused again at t = ", std::to_string(d.t_ns * 1e-9), " s");
        unused_warned_[i] = false;
        clearProblem("unused " + names_[i]);
        continue;
      }
      const int64_t since = std::max(master_->lastUsed(i), first_fused_);
      if (unused_warned_[i] || d.t_ns - since < unused_ns_) continue;
      unused_warned_[i] = true;
      setProblem("unused " + names_[i], names_[i] + " not fused for " +
                                            std::to_string((d.t_ns - since) / 1'000'000'000) +
                                            " s of data (t = " + std::to_string(d.t_ns * 1e-9) +
                                            " s): " + d.locals[i].why);
    }
  }

  std::optional<nav::FederatedMaster> master_;
  std::vector<std::string> names_;
  std::vector<std::string> topics_;  // each local's NavState topic
  std::vector<Clock::time_point> last_heard_, waiting_since_;
  Clock::time_point last_check_{};  // the last checkDead(): a long gap is a pause of the master
  std::vector<bool> unused_warned_;
  runtime::Publisher<msg::NavState> nav_;
  runtime::Publisher<msg::FilterHealth> health_;
  runtime::Publisher<msg::FusionCommand> reset_;
  double dead_after_s_ = 5;
  int64_t unused_ns_ = 0, first_fused_ = INT64_MIN;
  bool fusion_reset_ = false;
  uint32_t resets_ = 0;
  bool ran_ = false;                       // start() was called: the node started
  std::set<std::size_t> gone_unreported_;  // writers gone, no grid time decided since
  std::atomic<bool> settled_{true};        // publishDecisions(): for the node's main thread
  std::string last_detail_;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::IntegrationFilter;
FUSION_REGISTER_COMPONENT("integration_filter", IntegrationFilter)
