#pragma once
// The federated master's decisions as a pure unit (docs/DESIGN.md, "Time contract"): which locals
// are fused at each grid time, isolation, blame, re-admission and probation. Its output is a
// function of the locals' streams alone -- their stamps, sequence numbers and contents -- never of
// the order in which the streams interleave on arrival, of threads, or of one local's lead over
// another:
//
// - Each local publishes, in stamp order, a NavState at every grid time of its publish rate from
//   its first IMU sample on: an estimate, or a marker "no estimate" (aligning). The master's grid
//   (period_ns) is a multiple of every local's publish period (the loader checks it).
// - Grid time T is decided once every local's stream has reached T (a sample stamped >= T came):
//   then it is known, from the stream itself, whether that local has an estimate at T.
// - The one exception is a dead process: the caller (which owns the wall clock) may mark a local
//   dead (setDead) when nothing has come from it for a wall-clock bound while another local is
//   ahead of it. A dead local is not waited for until its next sample; that changes the result only
//   when a process really stopped or was cut off.
//
// The fusion itself is federated.hpp's (information form, first used local as reference); the
// consistency test, blame after re-centring and probation are those of integration_filter's
// README, moved here unchanged so they can be tested under any interleaving.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "fusion/nav/federated.hpp"

namespace fusion::nav {

struct FederatedMasterConfig {
  std::vector<std::string> locals;         // names, for the texts
  int64_t period_ns = 1'000'000'000;       // the master's grid
  double consistency_probability = 0.999;  // chi-square test of each local (9 dof)
  int isolate_after = 3;                   // consecutive failed tests that isolate a local
  int readmit_after = 5;                   // consecutive passed tests that re-admit it
  int64_t suspect_ns = 30'000'000'000;     // blamed first this long after re-centring
};

/// One NavState of a local as the master receives it.
struct LocalSample {
  int64_t t_ns = 0;
  uint64_t seq = 0;           // the local's publisher sequence number (restarts begin again)
  bool has_estimate = false;  // false: a "no estimate at t" marker (the local is aligning)
  NavEstimate estimate;       // when has_estimate
  uint32_t recentred = 0;     // NavState.recentred_counter
};

/// What happened to one local at one grid time.
struct LocalVerdict {
  bool has_estimate = false, used = false, isolated = false, dead = false;
  double statistic = -1;  // consistency statistic against the fused estimate (-1: none)
  std::string why;        // "" when used and consistent
};

struct MasterDecision {
  int64_t t_ns = 0;
  bool fused = false;  // false: nothing to fuse, or the fusion failed (why in detail)
  NavEstimate estimate;
  std::vector<LocalVerdict> locals;
  std::vector<std::string> events;  // isolations, re-admissions, blame, restarts: for the log
  int status = 2;                   // 0 every local used, 1 some, 2 none
  std::string detail;               // "used: a b; c: why"
};

class FederatedMaster {
 public:
  explicit FederatedMaster(FederatedMasterConfig config);

  enum class Take { kTaken, kLate, kBackwards };
  /// A local's next NavState, in its stream's order. kLate: for a grid time already decided
  /// (possible only after the local was marked dead): dropped. kBackwards: not after the
  /// stream's newest sample and not a restart (sequence numbers that begin again): dropped.
  Take push(std::size_t local, const LocalSample& s);

  /// Marks a local dead (not waited for) or alive, with the reason for the texts. A sample from
  /// a dead local makes it alive again.
  void setDead(std::size_t local, bool dead, const std::string& why = {});
  bool dead(std::size_t local) const { return locals_.at(local).dead; }

  /// Every grid time that can be decided now, in order (fused estimates and verdicts).
  std::vector<MasterDecision> decide();

  /// True when the next grid time waits for this local: another local's stream is past it and
  /// this one's is not (what a caller's dead-process bound looks at).
  bool waitingFor(std::size_t local) const;
  /// The next grid time to decide (INT64_MIN before any local has been heard).

  std::size_t size() const { return locals_.size(); }
  /// Grid times at which the local was fused, and the last one (INT64_MIN: never).
  long timesUsed(std::size_t local) const { return locals_.at(local).used_count; }
  int64_t lastUsed(std::size_t local) const { return locals_.at(local).last_used; }
  /// The latest verdict's reason for a local ("" when it was used).
  const std::string& lastWhy(std::size_t local) const { return locals_.at(local).why; }
  long decisions() const { return decisions_; }
  long fusions() const { return fusions_; }
  double threshold() const { return threshold_; }

 private:
  struct Local {
    std::map<int64_t, NavEstimate> states;  // estimates on the master's grid, not yet decided
    int64_t first = INT64_MIN, progress = INT64_MIN;  // first and newest stamp of the stream
    int64_t probation_from = INT64_MIN;               // a restart's first stamp, until decided
    bool heard = false, isolated = false, dead = false;
    uint64_t last_seq = 0;
    uint32_t recentred = 0;
    std::vector<int64_t> recentred_at;  // stamps at which the counter grew (recent ones)
    int fails = 0, passes = 0;
    long used_count = 0;
    int64_t last_used = INT64_MIN;
    std::string why, dead_why;
    bool suspectAt(int64_t t, int64_t window_ns) const;
  };
  MasterDecision decideAt(int64_t t);

  FederatedMasterConfig c_;
  std::vector<Local> locals_;
  double threshold_ = 0;
  int64_t next_ = INT64_MIN;
  long decisions_ = 0, fusions_ = 0;
};

}  // namespace fusion::nav
