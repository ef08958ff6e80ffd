#pragma once
// The synchronizer's core: merge several sample streams into one stream ordered by sample time,
// whatever order the samples arrive in, using per-source watermarks.
//
// Each source's watermark is the latest sample time it has delivered. A sample is released once
// every *active* source's watermark minus the reorder window has reached its time, so nothing
// earlier can still come;
// samples are released in (time, source id, arrival within the source) order. The output thus
// depends only on the samples, not on how deliveries of different sources interleave.
//
// Rules for bad timing, each counted per source:
// - duplicate:   same source and the same time as a sample already accepted  -> dropped
// - reordered:   earlier than the source's watermark but still after what was released, and
//                within reorder_window_ns of the watermark -> accepted, put in order
// - backwards:   more than reorder_window_ns before the source's own watermark (its clock jumped
//                back) -> dropped; its samples are accepted again once they pass the watermark
// - late:        at or before the time already released (the merge gave up waiting) -> dropped
// - far future:  more than max_future_ns after the source's own watermark (or, for its first
//                sample, after what was already released) -> dropped (a corrupt stamp, a clock
//                that jumped forward). Judged per source, so it does not depend on how the
//                deliveries of different sources interleave. A source that resumes after a gap
//                longer than that (a GNSS outage of minutes) is not dropped for ever: when the
//                sample after a far-future one follows it (at or after it, within
//                max_future_ns), the two agree that the source's time moved on, and that one is
//                accepted (counted in forward_jumps); a lone corrupt stamp is followed by a normal
//                one and stays dropped.
// - silent:      a source that delivered nothing for silence_timeout_ns of *arrival* time (the
//                runtime clock) stops holding the others back (except by silent_holdback_ns);
//                it rejoins with its next sample, whose earlier-than-released part counts as late.
//                A source set to be held while its writer is alive (setHeld, a data-paced
//                replay) is never silent while that writer is alive: arrival time then plays no
//                part and the output is a function of the samples alone, whatever the load.
// - ended:       a source whose writer is gone (writerGone: end of its stream, or its process
//                ended) is not waited for, and without holdback; a later sample (a new writer)
//                reopens it.
// Pure and single-threaded: the synchronizer component calls it from its strand.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace fusion::time {

struct MergeConfig {
  int64_t reorder_window_ns = 0;  // 0: a source must be in order
  int64_t max_future_ns = std::numeric_limits<int64_t>::max();
  int64_t silence_timeout_ns = std::numeric_limits<int64_t>::max();
  // While a source is silent, the others are released only up to their newest sample minus
  // this: room for the silent source's first sample after it comes back (a receiver whose fixes
  // arrive with latency), so that sample is merged instead of dropped as late.
  int64_t silent_holdback_ns = 0;
};

struct SourceCounters {
  uint64_t accepted = 0, released = 0, duplicate = 0, reordered = 0, late = 0, far_future = 0,
           backwards = 0, forward_jumps = 0;
  bool silent = false;
  bool ended = false;  // its writer is gone
};

template <class T>
class WatermarkMerger {
 public:
  struct Item {
    int64_t t_ns;
    int source;
    uint64_t order;  // arrival order within the source
    T value;
  };
  enum class Verdict { kAccepted, kReordered, kDuplicate, kLate, kFarFuture, kBackwards };

  explicit WatermarkMerger(MergeConfig config = {}) : config_(config) {
    if (config_.reorder_window_ns < 0 || config_.max_future_ns <= 0 ||
        config_.silence_timeout_ns <= 0)
      throw std::invalid_argument(
          "merge config: reorder_window_ns must be >= 0, max_future_ns and silence_timeout_ns > 0");
  }

  /// Registers a source; ids are dense from 0 in registration order (the tie-break order).
  int addSource(std::string name) {
    Source s;
    s.name = std::move(name);
    sources_.push_back(std::move(s));
    return static_cast<int>(sources_.size()) - 1;
  }

  /// Whether `source` is waited for whatever the arrival time while its writer is alive (a
  /// data-paced source: replay as fast as possible); default false.
  void setHeld(int source, bool held) { sources_.at(static_cast<std::size_t>(source)).held = held; }
  bool held(int source) const { return sources_.at(static_cast<std::size_t>(source)).held; }
  /// The source's writer is alive (DDS matched it): a held source is waited for from now on.
  void writerAlive(int source) {
    Source& s = sources_.at(static_cast<std::size_t>(source));
    s.alive = true;
    s.counters.ended = false;
  }
  /// The source's writer is gone: its stream ended (or its process did); no longer waited for.
  void writerGone(int source) {
    Source& s = sources_.at(static_cast<std::size_t>(source));
    s.alive = false;
    s.counters.ended = true;
  }

  /// A sample of `source` with sample time t_ns, arriving at now_ns (runtime clock).
  Verdict push(int source, int64_t t_ns, T value, int64_t now_ns) {
    Source& s = sources_.at(static_cast<std::size_t>(source));
    s.last_arrival_ns = now_ns;
    s.ever_arrived = true;
    s.counters.silent = false;
    s.counters.ended = false;
    const int64_t ref = s.has_watermark ? s.watermark_ns : released_any_ ? released_ns_ : kNone;
    // Unsigned difference: exact for t_ns > ref, and cannot overflow.
    if (ref != kNone && t_ns > ref &&
        static_cast<uint64_t>(t_ns) - static_cast<uint64_t>(ref) >
            static_cast<uint64_t>(config_.max_future_ns)) {
      const int64_t c = s.jump_candidate_ns;
      const bool confirmed = c != kNone && t_ns >= c &&
                             static_cast<uint64_t>(t_ns) - static_cast<uint64_t>(c) <=
                                 static_cast<uint64_t>(config_.max_future_ns);
      if (!confirmed) {
        s.jump_candidate_ns = t_ns;
        ++s.counters.far_future;
        return Verdict::kFarFuture;
      }
      ++s.counters.forward_jumps;  // the source's time moved on: accepted from here
    }
    s.jump_candidate_ns = kNone;
    if (s.has_watermark && t_ns < s.watermark_ns &&
        s.watermark_ns - t_ns > config_.reorder_window_ns) {
      ++s.counters.backwards;
      return Verdict::kBackwards;
    }
    if (released_any_ && t_ns <= released_ns_) {
      ++s.counters.late;
      return Verdict::kLate;
    }
    Verdict v = Verdict::kAccepted;
    if (s.has_watermark && t_ns <= s.watermark_ns) {
      if (s.times.count(t_ns)) {
        ++s.counters.duplicate;
        return Verdict::kDuplicate;
      }
      ++s.counters.reordered;
      v = Verdict::kReordered;
    }
    if (!s.has_watermark || t_ns > s.watermark_ns) s.watermark_ns = t_ns;
    s.has_watermark = true;
    s.times.insert(t_ns);
    ++s.counters.accepted;
    pending_.emplace(Key{t_ns, source, s.next_order++}, std::move(value));
    return v;
  }

  /// Releases, in order, every pending sample that no active source can precede any more.
  /// A source unheard for silence_timeout_ns (arrival time) is no longer waited for, unless it
  /// is held and its writer alive; an ended source is not waited for.
  std::vector<Item> release(int64_t now_ns) {
    if (!started_) {  // a source not heard from yet counts as heard at the first release
      started_ = true;
      start_ns_ = now_ns;
    }
    int64_t horizon = std::numeric_limits<int64_t>::max();
    int64_t newest = kNone;
    bool any_silent = false;
    for (auto& s : sources_) {
      if (s.has_watermark) newest = std::max(newest, s.watermark_ns);
      if (s.counters.ended) {
        s.counters.silent = false;
        continue;
      }
      const int64_t heard = s.ever_arrived ? s.last_arrival_ns : start_ns_;
      s.counters.silent = !(s.held && s.alive) && now_ns - heard >= config_.silence_timeout_ns;
      if (s.counters.silent) {
        any_silent = true;
        continue;
      }
      // A sample up to reorder_window_ns behind the watermark may still come: hold back by it.
      horizon =
          std::min(horizon, s.has_watermark ? s.watermark_ns - config_.reorder_window_ns : kNone);
    }
    if (any_silent && newest != kNone && config_.silent_holdback_ns > 0)
      horizon = std::min(horizon, newest - config_.silent_holdback_ns);
    return releaseUpTo(horizon);
  }

  /// Releases everything pending (end of a log).
  std::vector<Item> flush() { return releaseUpTo(std::numeric_limits<int64_t>::max()); }

  const SourceCounters& counters(int source) const {
    return sources_.at(static_cast<std::size_t>(source)).counters;
  }
  const std::string& name(int source) const {
    return sources_.at(static_cast<std::size_t>(source)).name;
  }
  std::size_t pending() const { return pending_.size(); }
  int sources() const { return static_cast<int>(sources_.size()); }

 private:
  static constexpr int64_t kNone = std::numeric_limits<int64_t>::min();
  struct Key {
    int64_t t;
    int source;
    uint64_t order;
    bool operator<(const Key& o) const {
      if (t != o.t) return t < o.t;
      if (source != o.source) return source < o.source;
      return order < o.order;
    }
  };
  struct Source {
    std::string name;
    bool has_watermark = false, ever_arrived = false, held = false, alive = false;
    int64_t watermark_ns = 0, last_arrival_ns = 0;
    int64_t jump_candidate_ns = kNone;  // the last far-future sample, if the one before
    uint64_t next_order = 0;
    std::multiset<int64_t> times;  // accepted, not yet released (duplicate detection)
    SourceCounters counters;
  };

  std::vector<Item> releaseUpTo(int64_t horizon) {
    std::vector<Item> out;
    while (!pending_.empty() && pending_.begin()->first.t <= horizon) {
      auto it = pending_.begin();
      Source& s = sources_[static_cast<std::size_t>(it->first.source)];
      s.times.erase(s.times.find(it->first.t));
      ++s.counters.released;
      released_ns_ = it->first.t;
      released_any_ = true;
      out.push_back(Item{it->first.t, it->first.source, it->first.order, std::move(it->second)});
      pending_.erase(it);
    }
    return out;
  }

  MergeConfig config_;
  std::vector<Source> sources_;
  std::map<Key, T> pending_;
  int64_t released_ns_ = 0;
  bool released_any_ = false;
  bool started_ = false;
  int64_t start_ns_ = 0;
};

}  // namespace fusion::time
