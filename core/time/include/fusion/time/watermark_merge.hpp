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
// - far future:  a stamp that jumps ahead of its source's own time (more than a few of its typical
//                intervals, fusion::time::StreamTime) does not move that time: it is held until
//                the other sources' time reaches it (a GNSS back after an outage, an IMU after a
//                gap: then it and what followed it are merged), and refused if its own source
//                goes on from where it was (a bad or forged stamp), if it is more than
//                max_future_ns ahead of the other sources, or at the end. Each refused one is
//                counted here; the confirmed jumps in forward_jumps. A refused jump never makes the
//                source's real samples "backwards" or "late". With no other source to
//                corroborate, a chain of consistent samples spanning StreamTimeConfig's
//                confirm_span_ns confirms the jump.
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

#include "fusion/time/stream_time.hpp"

namespace fusion::time {

struct MergeConfig {
  int64_t reorder_window_ns = 0;  // 0: a source must be in order
  int64_t max_future_ns = std::numeric_limits<int64_t>::max();
  int64_t silence_timeout_ns = std::numeric_limits<int64_t>::max();
  // While a source is silent, the others are released only up to their newest sample minus
  // this: room for the silent source's first sample after it comes back (a receiver whose fixes
  // arrive with latency), so that sample is merged instead of dropped as late.
  int64_t silent_holdback_ns = 0;
  // A source's time and its jumps (min_step_ns is at least the reorder window; max_future_ns and
  // max_lead_ns are taken from here).
  StreamTimeConfig stream;
};

struct SourceCounters {
  uint64_t accepted = 0, released = 0, duplicate = 0, reordered = 0, late = 0, far_future = 0,
           backwards = 0, forward_jumps = 0;
  uint64_t held = 0;  // jump samples held now, waiting for the other sources' time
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
  enum class Verdict { kAccepted, kReordered, kDuplicate, kLate, kFarFuture, kBackwards, kHeld };

  explicit WatermarkMerger(MergeConfig config = {}) : config_(config) {
    if (config_.reorder_window_ns < 0 || config_.max_future_ns <= 0 ||
        config_.silence_timeout_ns <= 0)
      throw std::invalid_argument(
          "merge config: reorder_window_ns must be >= 0, max_future_ns and silence_timeout_ns > 0");
    config_.stream.max_future_ns = config_.max_future_ns;
    config_.stream.min_step_ns =
        std::max<int64_t>({config_.stream.min_step_ns, config_.reorder_window_ns, int64_t{1}});
    config_.stream.max_lead_ns = std::max(config_.stream.max_lead_ns, config_.reorder_window_ns);
  }

  /// Registers a source; ids are dense from 0 in registration order (the tie-break order).
  int addSource(std::string name) {
    sources_.emplace_back(std::move(name), config_.stream);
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

  /// A sample of `source` with sample time t_ns, arriving at now_ns (runtime clock). Its verdict;
  /// held jump samples of any source that it lets through are merged with it.
  Verdict push(int source, int64_t t_ns, T value, int64_t now_ns) {
    Source& s = sources_.at(static_cast<std::size_t>(source));
    // One buffer for every push: no allocation per sample on the synchronizer's hot path.
    std::vector<typename StreamTime<T>::Sample>& out = scratch_;
    out.clear();
    const auto g = s.time.push(t_ns, std::move(value), vehicleTime(source), out);
    // Only a sample its time lets through says the source is there: refused or held stamps (a
    // flood of forged ones) keep no silent source holding the others back.
    if (!out.empty()) {
      s.last_arrival_ns = now_ns;
      s.ever_arrived = true;
      s.counters.silent = false;
      s.counters.ended = false;
    }
    Verdict v = g == StreamTime<T>::Verdict::kHeld ? Verdict::kHeld : Verdict::kFarFuture;
    for (auto& o : out) {
      const Verdict a = admit(s, source, o.t_ns, std::move(o.value));
      if (o.pushed) v = a;
    }
    sync(s);
    if (!out.empty()) corroborateOthers(source);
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
    bool any_silent = false, any_held = false;
    for (auto& s : sources_) {
      const int64_t heard = s.ever_arrived ? s.last_arrival_ns : start_ns_;
      s.counters.silent =
          !s.counters.ended && !(s.held && s.alive) && now_ns - heard >= config_.silence_timeout_ns;
      any_silent = any_silent || s.counters.silent;
      any_held = any_held || s.time.held() > 0;
    }
    if (any_held) corroborateOthers(-1);  // a source fell silent: its time no longer counts
    bool all_ended = true;
    for (const auto& s : sources_)
      all_ended = all_ended && s.counters.ended;
    if (all_ended && any_held) endHeld();  // nothing can corroborate or refute them any more
    int64_t horizon = std::numeric_limits<int64_t>::max();
    int64_t newest = kNone;
    for (auto& s : sources_) {
      if (s.has_watermark) newest = std::max(newest, s.watermark_ns);
      if (s.counters.ended || s.counters.silent) continue;
      // A sample up to reorder_window_ns behind the watermark may still come: hold back by it.
      horizon =
          std::min(horizon, s.has_watermark ? s.watermark_ns - config_.reorder_window_ns : kNone);
    }
    if (any_silent && newest != kNone && config_.silent_holdback_ns > 0)
      horizon = std::min(horizon, newest - config_.silent_holdback_ns);
    return releaseUpTo(horizon);
  }

  /// Releases everything pending (end of a log). Held jump samples that the other sources'
  /// time reached are merged first; the rest are refused.
  std::vector<Item> flush() {
    endHeld();
    return releaseUpTo(std::numeric_limits<int64_t>::max());
  }

  const SourceCounters& counters(int source) const {
    return sources_.at(static_cast<std::size_t>(source)).counters;
  }
  const std::string& name(int source) const {
    return sources_.at(static_cast<std::size_t>(source)).name;
  }
  std::size_t pending() const { return pending_.size(); }
  /// Jump samples held over every source, waiting for corroboration.
  std::size_t heldJumps() const {
    std::size_t n = 0;
    for (const auto& s : sources_)
      n += s.time.held();
    return n;
  }
  int sources() const { return static_cast<int>(sources_.size()); }

 private:
  // The end of every stream: held samples that another source's time (ended or not) reached are
  // merged, the rest refused.
  void endHeld() {
    for (std::size_t i = 0; i < sources_.size(); ++i) {
      Source& s = sources_[i];
      std::vector<typename StreamTime<T>::Sample> out;
      int64_t v = StreamTime<T>::kUnknown;  // every other source, ended or not
      for (std::size_t j = 0; j < sources_.size(); ++j)
        if (j != i && sources_[j].time.hasTime()) v = std::max(v, sources_[j].time.time());
      s.time.end(v, out);
      for (auto& x : out)
        admit(s, static_cast<int>(i), x.t_ns, std::move(x.value));
      sync(s);
    }
  }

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
    Source(std::string n, const StreamTimeConfig& c) : name(std::move(n)), time(c) {}
    std::string name;
    StreamTime<T> time;  // the source's time: its jumps held until corroborated
    bool has_watermark = false, ever_arrived = false, held = false, alive = false;
    int64_t watermark_ns = 0, last_arrival_ns = 0;
    uint64_t next_order = 0;
    std::multiset<int64_t> times;  // accepted, not yet released (duplicate detection)
    SourceCounters counters;
  };

  // The merge's own rules for a sample its source's time let through.
  Verdict admit(Source& s, int source, int64_t t_ns, T value) {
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

  // The time the other sources are at, for `source`'s jumps: the newest of the sources that
  // are neither ended nor silent nor in doubt themselves (holding a jump); unknown when there is
  // none (two sources that jump together, a receiver's fixes and raw epochs after an outage,
  // then confirm their jumps by their own chains).
  int64_t vehicleTime(int source) const {
    int64_t v = StreamTime<T>::kUnknown;
    for (std::size_t i = 0; i < sources_.size(); ++i) {
      const Source& o = sources_[i];
      if (static_cast<int>(i) == source || o.counters.ended || o.counters.silent ||
          !o.time.hasTime() || o.time.held() > 0)
        continue;
      v = std::max(v, o.time.time());
    }
    return v;
  }

  void sync(Source& s) {
    s.counters.far_future = s.time.counters().refused;
    s.counters.forward_jumps = s.time.counters().jumps;
    s.counters.held = s.time.held();
  }

  // A source's time moved: the others' held jumps it reached are merged.
  void corroborateOthers(int moved) {
    for (bool again = true; again;) {
      again = false;
      for (std::size_t i = 0; i < sources_.size(); ++i) {
        Source& o = sources_[i];
        if (static_cast<int>(i) == moved || o.time.held() == 0) continue;
        std::vector<typename StreamTime<T>::Sample> out;
        o.time.corroborate(vehicleTime(static_cast<int>(i)), out);
        for (auto& x : out)
          admit(o, static_cast<int>(i), x.t_ns, std::move(x.value));
        sync(o);
        again = again || !out.empty();
      }
    }
  }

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
  std::vector<typename StreamTime<T>::Sample> scratch_;  // push()'s samples to admit
  std::vector<Source> sources_;
  std::map<Key, T> pending_;
  int64_t released_ns_ = 0;
  bool released_any_ = false;
  bool started_ = false;
  int64_t start_ns_ = 0;
};

}  // namespace fusion::time
