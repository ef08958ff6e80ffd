#pragma once
// Alignment of chosen streams to a reference stream, downstream of the WatermarkMerger: for every
// reference sample at t_r, each aligned stream's value at t_r is interpolated between its samples
// just before and just after t_r (linear for vectors, slerp for attitude: the caller's
// interpolate function, see interpolate.hpp) and emitted right after the reference sample with
// stamp t_r. Aligned streams' own samples are consumed, not passed on; all other streams pass
// through. The output stays in time order: anything behind a reference sample that still waits
// for its "after" sample waits too.
//
// Rules: no interpolation across a gap longer than max_gap_ns (counted as `gap`), none before an
// aligned stream's first sample (`unaligned`); a reference sample gives up on a stream once the
// merged stream is max_gap_ns past it without that stream's next sample (`unaligned`). All of it
// is a function of the merged sequence alone, so it is as deterministic as the merge.
// Pure and single-threaded.

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <vector>

namespace fusion::time {

template <class T>
class Aligner {
 public:
  struct Sample {
    int64_t t_ns;
    int source;
    T value;
    bool interpolated = false;
  };
  using Interpolate = std::function<T(const T& before, const T& after, double fraction)>;
  struct Counters {
    uint64_t interpolated = 0, gap = 0, unaligned = 0;
  };

  /// reference < 0: no alignment (everything passes through).
  Aligner(int reference, std::vector<int> aligned, int64_t max_gap_ns, Interpolate interpolate)
      : reference_(reference), max_gap_ns_(max_gap_ns), interpolate_(std::move(interpolate)) {
    for (int s : aligned)
      if (s != reference) streams_[s];
  }

  /// The next sample of the merged stream (non-decreasing time); returns what is now complete.
  std::vector<Sample> push(int64_t t_ns, int source, T value) {
    std::vector<Sample> out;
    auto st = streams_.find(source);
    if (reference_ < 0 || (st == streams_.end() && source != reference_)) {
      queue_.push_back(Entry{Sample{t_ns, source, std::move(value)}, {}, {}});
    } else if (source == reference_) {
      Entry e{Sample{t_ns, source, std::move(value)}, {}, {}};
      for (auto& [s, state] : streams_) {
        (void)state;
        e.waiting.push_back(s);
      }
      queue_.push_back(std::move(e));
    } else {
      // An aligned stream's sample: it is the "after" sample of every waiting reference.
      Stream& s = st->second;
      for (auto& e : queue_) {
        if (e.sample.source != reference_) continue;
        auto w = std::find(e.waiting.begin(), e.waiting.end(), source);
        if (w == e.waiting.end()) continue;
        if (e.sample.t_ns > t_ns) break;  // later references wait for a later sample
        e.waiting.erase(w);
        if (!s.last) {
          ++counters_[source].unaligned;
        } else if (t_ns - s.last->t_ns > max_gap_ns_) {
          ++counters_[source].gap;
        } else {
          const double span = static_cast<double>(t_ns - s.last->t_ns);
          const double f =
              span > 0 ? static_cast<double>(e.sample.t_ns - s.last->t_ns) / span : 1.0;
          e.aligned.push_back(
              Sample{e.sample.t_ns, source, interpolate_(s.last->value, value, f), true});
          ++counters_[source].interpolated;
        }
      }
      s.last = Sample{t_ns, source, std::move(value)};
    }
    giveUp(t_ns);
    drain(out);
    return out;
  }

  /// End of the stream: everything still waiting is emitted without its missing alignments.
  std::vector<Sample> flush() {
    giveUp(INT64_MAX);
    std::vector<Sample> out;
    drain(out);
    return out;
  }

  const Counters& counters(int source) { return counters_[source]; }
  std::size_t waiting() const { return queue_.size(); }

 private:
  struct Entry {
    Sample sample;
    std::vector<int> waiting;     // aligned streams whose "after" sample has not come
    std::vector<Sample> aligned;  // interpolated values, in the order they completed
  };
  struct Stream {
    std::optional<Sample> last;
  };

  void giveUp(int64_t now_t) {
    for (auto& e : queue_) {
      if (e.waiting.empty()) continue;
      if (now_t != INT64_MAX && now_t - e.sample.t_ns <= max_gap_ns_) break;
      for (int s : e.waiting)
        ++counters_[s].unaligned;
      e.waiting.clear();
    }
  }

  void drain(std::vector<Sample>& out) {
    while (!queue_.empty() && queue_.front().waiting.empty()) {
      Entry& e = queue_.front();
      out.push_back(std::move(e.sample));
      // Aligned values in stream-id order, whatever order their samples came in.
      std::sort(e.aligned.begin(), e.aligned.end(),
                [](const Sample& a, const Sample& b) { return a.source < b.source; });
      for (auto& a : e.aligned)
        out.push_back(std::move(a));
      queue_.pop_front();
    }
  }

  int reference_;
  int64_t max_gap_ns_;
  Interpolate interpolate_;
  std::map<int, Stream> streams_;
  std::map<int, Counters> counters_;
  std::deque<Entry> queue_;
};

}  // namespace fusion::time
