#include "fusion/nav/federated_master.hpp"

#include <algorithm>
#include <cstdio>

#include "fusion/estimation/consistency.hpp"
#include "fusion/nav/ins_timeline.hpp"

namespace fusion::nav {

namespace {
std::string seconds(int64_t t_ns) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", static_cast<double>(t_ns) * 1e-9);
  return b;
}
std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
}  // namespace

bool FederatedMaster::Local::suspectAt(int64_t t, int64_t window_ns) const {
  for (int64_t r : recentred_at)
    if (r <= t && r >= t - window_ns) return true;
  return false;
}

FederatedMaster::FederatedMaster(FederatedMasterConfig c) : c_(std::move(c)) {
  if (c_.locals.empty()) throw estimation::ConfigError("locals", "at least one local filter", "");
  if (c_.period_ns <= 0)
    throw estimation::ConfigError("period_ns", "must be > 0", std::to_string(c_.period_ns));
  locals_.resize(c_.locals.size());
  threshold_ = estimation::chiSquareQuantile(c_.consistency_probability, 9);
}

FederatedMaster::Take FederatedMaster::push(std::size_t k, const LocalSample& s) {
  Local& l = locals_.at(k);
  const bool restart = l.heard && s.seq < l.last_seq;
  if (l.heard && !restart && s.t_ns <= l.progress) return Take::kBackwards;
  if (!l.heard) l.first = s.t_ns;
  if (restart) {
    // A local that restarted is on probation from its first new sample on (not before: the
    // grid times before it may not be decided yet): used again after readmit_after passed tests.
    l.probation_from = s.t_ns;
    l.states.erase(l.states.lower_bound(s.t_ns), l.states.end());
  }
  l.heard = true;
  l.dead = false;
  l.last_seq = s.seq;
  l.progress = s.t_ns;
  if (s.recentred != l.recentred) {
    if (s.recentred > l.recentred) l.recentred_at.push_back(s.t_ns);
    l.recentred = s.recentred;
  }
  // Past the last decided grid time: only a local taken as dead (or one whose stamps restarted
  // lower) can be there.
  if (next_ != INT64_MIN && s.t_ns <= next_ - c_.period_ns) return Take::kLate;
  if (s.has_estimate && s.t_ns % c_.period_ns == 0) l.states[s.t_ns] = s.estimate;
  return Take::kTaken;
}

void FederatedMaster::setDead(std::size_t k, bool dead, const std::string& why) {
  Local& l = locals_.at(k);
  l.dead = dead;
  l.dead_why = why;
}

bool FederatedMaster::waitingFor(std::size_t k) const {
  const Local& me = locals_.at(k);
  if (me.dead) return false;
  const int64_t t = next_ != INT64_MIN ? next_ : INT64_MIN;
  bool other_ahead = false;
  for (std::size_t i = 0; i < locals_.size(); ++i)
    if (i != k && locals_[i].heard && (t == INT64_MIN || locals_[i].progress >= t))
      other_ahead = true;
  if (!other_ahead) return false;
  return !me.heard || (t != INT64_MIN && me.progress < t);
}

std::vector<MasterDecision> FederatedMaster::decide() {
  std::vector<MasterDecision> out;
  if (next_ == INT64_MIN) {
    // The grid starts at the first grid time of the earliest stream, once every live local has
    // been heard (so it does not depend on which stream arrived first).
    int64_t first = INT64_MAX;
    for (const auto& l : locals_) {
      if (!l.heard && !l.dead) return out;
      if (l.heard) first = std::min(first, l.first);
    }
    if (first == INT64_MAX) return out;
    next_ = gridCeil(first, c_.period_ns);
  }
  for (;;) {
    bool any_live = false;
    for (const auto& l : locals_) {
      if (l.dead) continue;
      any_live = true;
      if (!l.heard || l.progress < next_) return out;
    }
    if (!any_live) return out;
    out.push_back(decideAt(next_));
    next_ += c_.period_ns;
  }
}

MasterDecision FederatedMaster::decideAt(int64_t t) {
  MasterDecision d;
  d.t_ns = t;
  ++decisions_;
  const std::size_t n = locals_.size();
  d.locals.resize(n);
  std::vector<std::size_t> with, used;
  for (std::size_t i = 0; i < n; ++i) {
    Local& l = locals_[i];
    LocalVerdict& v = d.locals[i];
    if (l.probation_from != INT64_MIN && t >= l.probation_from) {
      l.probation_from = INT64_MIN;
      l.isolated = true;
      l.passes = l.fails = 0;
      d.events.push_back(c_.locals[i] +
                         " restarted (its sequence numbers began again): on "
                         "probation from t = " +
                         seconds(t) + " s");
    }
    v.dead = l.dead;
    v.isolated = l.isolated;
    v.has_estimate = l.states.count(t) > 0;
    if (!v.has_estimate) {
      l.why = l.dead ? "dead (" + l.dead_why + ")"
                     : "no estimate at t = " + seconds(t) + " s (aligning or not published)";
      l.passes = 0;
      continue;
    }
    with.push_back(i);
    if (!l.isolated) used.push_back(i);
  }
  if (used.empty()) used = with;  // every local with an estimate is isolated: fuse them anyway
  auto fuse = [&](const std::vector<std::size_t>& which, NavEstimate* f) {
    std::vector<const NavEstimate*> in;
    for (std::size_t i : which)
      in.push_back(&locals_[i].states.at(t));
    if (fuseEstimates(in, f) != estimation::Status::kOk) return false;
    f->t_ns = t;
    return true;
  };
  NavEstimate f;
  bool ok = !used.empty() && fuse(used, &f);
  if (ok) {
    // A local that fails the test right after re-centring on a measurement its own gate had
    // rejected is blamed first: left out at once, the others fused without it.
    std::vector<std::size_t> blamed, rest;
    for (std::size_t i : used)
      (locals_[i].suspectAt(t, c_.suspect_ns) &&
               consistencyStatistic(locals_[i].states.at(t), f) > threshold_
           ? blamed
           : rest)
          .push_back(i);
    if (!blamed.empty() && !rest.empty()) {
      for (std::size_t i : blamed) {
        locals_[i].fails = std::max(locals_[i].fails, c_.isolate_after - 1);
        d.events.push_back(c_.locals[i] + " at t = " + seconds(t) +
                           " s: inconsistent right after re-centring on a rejected measurement: "
                           "left out");
      }
      used = rest;
      ok = fuse(used, &f);
    }
  }
  if (ok) {
    // Consistency of every local with an estimate (isolated ones included: how they recover).
    for (std::size_t i : with) {
      Local& l = locals_[i];
      const double stat = consistencyStatistic(l.states.at(t), f);
      d.locals[i].statistic = stat;
      if (stat > threshold_) {
        l.passes = 0;
        if (++l.fails >= c_.isolate_after && !l.isolated) {
          l.isolated = true;
          d.events.push_back("isolated " + c_.locals[i] + " at t = " + seconds(t) +
                             " s: inconsistent with the fused estimate (" + number(stat) + " > " +
                             number(threshold_) + ")");
        }
        l.why = "inconsistent (" + number(stat) + " > " + number(threshold_) + ")";
      } else {
        l.fails = 0;
        if (l.isolated && ++l.passes >= c_.readmit_after) {
          l.isolated = false;
          d.events.push_back("re-admitted " + c_.locals[i] + " at t = " + seconds(t) + " s");
        }
        l.why = l.isolated ? "isolated, recovering" : "";
      }
    }
    for (std::size_t i : used) {
      d.locals[i].used = true;
      ++locals_[i].used_count;
      locals_[i].last_used = t;
    }
    d.fused = true;
    d.estimate = f;
    ++fusions_;
  }
  for (std::size_t i = 0; i < n; ++i) {
    d.locals[i].isolated = locals_[i].isolated;
    d.locals[i].why = locals_[i].why;
    // Estimates at or before t are decided, and re-centrings older than any later test needs:
    // forget them (relative to t, never to a stream's newest sample, which would depend on how
    // far that stream ran ahead).
    auto& st = locals_[i].states;
    st.erase(st.begin(), st.upper_bound(t));
    auto& rc = locals_[i].recentred_at;
    while (!rc.empty() && rc.front() < t - c_.suspect_ns)
      rc.erase(rc.begin());
  }
  std::size_t n_used = 0;
  for (const auto& v : d.locals)
    n_used += v.used;
  d.status = n_used == 0 ? 2 : (n_used < n ? 1 : 0);
  if (!ok && !with.empty()) d.detail = "fusion failed (a covariance not positive definite)";
  if (with.empty()) d.detail = "no local has an estimate";
  if (d.fused) {
    d.detail = "used:";
    for (std::size_t i = 0; i < n; ++i)
      if (d.locals[i].used) d.detail += " " + c_.locals[i];
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!d.locals[i].why.empty()) d.detail += "; " + c_.locals[i] + ": " + d.locals[i].why;
  return d;
}

}  // namespace fusion::nav
