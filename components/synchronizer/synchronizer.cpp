// synchronizer: merges the imu, mag, gnss and gnss_raw streams into one topic ordered by sample
// time (core/time WatermarkMerger), optionally aligns streams to a reference stream by
// interpolation (core/time Aligner), applies per-source clock offsets, and rejects bad samples. Its
// output is a function of the input samples alone: the same log gives the same output in one
// process, across processes and at any replay speed (when no source is given up on, see
// max_wait_ms). A data-paced source (a replay driver at speed 0, `lossless`) is never given up on
// while its writer lives, so there the output does not depend on the machine's load either.
#include <atomic>
#include <cmath>
#include <sstream>

#include "fusion/estimation/status.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/time/align.hpp"
#include "fusion/time/watermark_merge.hpp"
#include "synchronizer_samples.hpp"
#include "synchronizer_spec.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

const char* kStreams[] = {"imu", "mag", "gnss", "gnss_raw"};
constexpr int kStreamCount = 4;

class Synchronizer : public runtime::Component {
 public:
  static ComponentSpec describe() { return synchronizer::describe(); }

  void configure() override {
    const auto& p = params();
    merger_.emplace(synchronizer::mergeConfig(p));
    limits_ = synchronizer::sampleLimits(p);
    const std::vector<std::string> streams = runtime::splitList(p.getString("streams"));
    for (int k = 0; k < kStreamCount; ++k)
      id_[k] = -1;
    const std::string lossless = p.getString("lossless");
    for (const auto& s : streams) {
      const int k = index(s, "streams");
      id_[k] = merger_->addSource(s);
      offset_ns_[k] = std::llround(p.getDouble(s + "_clock_offset_s") * 1e9);
      const bool held = lossless == "on" || (lossless == "auto" && dataPaced(s));
      merger_->setHeld(id_[k], held);
      if (held) held_ += (held_.empty() ? "" : ", ") + s;
    }
    if (!held_.empty())
      log().info("lossless: ", held_, " waited for while its writer is alive (max_wait_ms ",
                 p.getDouble("max_wait_ms"), " only until a writer appears)");
    const std::string ref = p.getString("reference");
    std::vector<int> aligned;
    for (const auto& s : runtime::splitList(p.getString("align"))) {
      const int k = index(s, "align");
      if (k == 3)
        throw estimation::ConfigError(name() + ".parameters.align",
                                      "raw GNSS measurements are not interpolated (each epoch is "
                                      "fused at its own stamp)",
                                      s);
      if (id_[k] < 0 || s == ref || ref.empty())
        throw estimation::ConfigError(
            name() + ".parameters.align",
            "each aligned stream must be merged and differ from a set reference", s);
      aligned.push_back(id_[k]);
    }
    if (!ref.empty() && id_[index(ref, "reference")] < 0)
      throw estimation::ConfigError(name() + ".parameters.reference",
                                    "must be one of the merged streams", ref);
    aligner_.emplace(ref.empty() ? -1 : id_[index(ref, "reference")], aligned,
                     std::llround(p.getDouble("max_gap_ms") * 1e6), synchronizer::interpolate);
    out_ = advertise<msg::SyncedBatch>("out");
    batch_max_ = static_cast<std::size_t>(p.getInt("batch_max"));
    const std::string flow = p.getString("flow_control");
    if (flow == "true" || (flow == "auto" && !held_.empty())) out_.flowControl();
    if (id_[0] >= 0)
      input<msg::Imu>(0, [](msg::SyncedSample& s, const msg::Imu& m) { s.imu().push_back(m); });
    if (id_[1] >= 0)
      input<msg::MagneticField>(
          1, [](msg::SyncedSample& s, const msg::MagneticField& m) { s.mag().push_back(m); });
    if (id_[2] >= 0)
      input<msg::GnssFix>(
          2, [](msg::SyncedSample& s, const msg::GnssFix& m) { s.gnss().push_back(m); });
    if (id_[3] >= 0)
      input<msg::GnssRaw>(
          3, [](msg::SyncedSample& s, const msg::GnssRaw& m) { s.gnss_raw().push_back(m); });
    every(0.05, [this] { release(); });
    every(0.25, [this] { report(); });
  }

  void start() override { ran_ = true; }
  // Samples the merger holds are released by data or by the wall-clock wait for a silent
  // source; the aligner's (waiting for an interpolation partner) only by data or at stop().
  bool settled() const override { return settled_.load(std::memory_order_relaxed); }
  void stop() override {
    if (ran_) send();  // a burst's batch cut short by the stop
    report();
    if (!ran_) return;
    // A lossless source lost samples: the run's output depended on timing.
    for (int k = 0; k < kStreamCount; ++k)
      if (id_[k] >= 0 && merger_->held(id_[k]) && merger_->counters(id_[k]).late > 0)
        setProblem(std::string(kStreams[k]) + " late",
                   std::to_string(merger_->counters(id_[k]).late) + " " + kStreams[k] +
                       " samples dropped as late although the source is lossless (its writer "
                       "appeared only after max_wait_ms, or it sent out of order beyond "
                       "reorder_window_ms): the output depended on timing");
  }

  // A source's writer matched (waited for from now on if lossless) or is gone (its stream
  // ended, or its process did): not waited for any more.
  void onTopicEvent(const std::string& role, const runtime::TopicEvent& e) override {
    Component::onTopicEvent(role, e);
    using K = runtime::TopicEvent::Kind;
    for (int k = 0; k < kStreamCount; ++k) {
      if (role != kStreams[k] || id_[k] < 0) continue;
      if (e.kind == K::kMatched) merger_->writerAlive(id_[k]);
      if (e.kind == K::kUnmatched && e.total == 0) {
        merger_->writerGone(id_[k]);
        log().info(role,
                   ": writer gone (end of its stream, or its process ended): no longer "
                   "waited for");
        release();
      }
    }
  }

 private:
  // The stream's topic is published only by drivers replaying as fast as possible.
  bool dataPaced(const std::string& role) const {
    const auto* in = launchConfig().components.at(name()).topic(role);
    return in && runtime::dataPaced(launchConfig(), in->topic);
  }

  int index(const std::string& s, const char* key) const {
    for (int k = 0; k < kStreamCount; ++k)
      if (s == kStreams[k]) return k;
    throw estimation::ConfigError(name() + ".parameters." + key,
                                  "unknown stream (known: imu, mag, gnss, gnss_raw)", s);
  }
  // Stream k's messages: checked once, put into a synchronized sample, merged.
  template <class Msg, class Put>
  void input(int k, Put put) {
    subscribe<Msg>(kStreams[k], [this, k, put](const Msg& m) {
      const auto v = synchronizer::check(m, limits_);
      msg::SyncedSample s;
      put(s, m);
      accept(k, m.header(), std::move(s), v);
    });
  }

  void accept(int k, const msg::Header& h, msg::SyncedSample s,
              const sensors::SampleVerdict& check) {
    if (!check.ok()) {
      ++counter(std::string(kStreams[k]) + "_rejected_" + sensors::toString(check.fault));
      if (++invalid_logged_ <= 20)
        log().warn("rejected ", kStreams[k], " sample ", h.source(), "#", h.seq(),
                   " t=", h.stamp_ns(), ": ", sensors::toString(check.fault), " in ", check.field,
                   invalid_logged_ == 20 ? " (the 20th: no more of these are logged; the "
                                           "heartbeat counts them)"
                                         : "");
      return;
    }
    const int64_t t = h.stamp_ns() + offset_ns_[k];
    s.stream(kStreams[k]);
    s.origin(h.source());
    s.origin_seq(h.seq());
    s.interpolated(false);
    const auto v = merger_->push(id_[k], t, std::move(s), clock().now_ns());
    using V = time::WatermarkMerger<msg::SyncedSample>::Verdict;
    if (v == V::kHeld) {
      log().debug(kStreams[k], " sample ", h.source(), "#", h.seq(), " t=", t,
                  " jumps ahead of its stream's time: held until the other streams reach it");
    } else if (v != V::kAccepted && v != V::kReordered && ++timing_logged_ <= 20) {
      log().warn(kStreams[k], " sample ", h.source(), "#", h.seq(), " t=", t, " dropped: ",
                 v == V::kDuplicate ? "duplicate"
                 : v == V::kLate    ? "late (already released past it)"
                 : v == V::kFarFuture
                     ? "far future (more than max_future_s ahead of the other streams)"
                     : "backwards (its clock jumped back)");
    }
    // More input queued behind this sample (a burst: a replay, or samples that arrived
    // together): what it releases waits for the burst's end, one message instead of one per
    // sample. The last input of a burst sends, so nothing waits longer than its burst.
    release(/*hold=*/callbacksQueued() > 0);
  }

  // What one release gives goes out together: in batches of at most batch_max samples, one
  // message each (a message that crosses processes costs its readers a wake-up); held, the
  // samples stay in the batch until a release that is not (or the batch is full).
  void release(bool hold = false) {
    for (auto& item : merger_->release(clock().now_ns()))
      for (auto& a : aligner_->push(item.t_ns, item.source, std::move(item.value)))
        emit(a);
    if (!hold) send();
    settled_.store(merger_->pending() == 0 && merger_->heldJumps() == 0 && batch_.samples().empty(),
                   std::memory_order_relaxed);
  }

  void emit(time::Aligner<msg::SyncedSample>::Sample& a) {
    msg::SyncedSample& s = a.value;
    s.header().stamp_ns(a.t_ns);
    s.header().seq(sample_seq_++);
    s.header().source(name());
    s.header().frame_id("");
    s.interpolated(a.interpolated);
    for (auto& m : s.imu())
      m.header().stamp_ns(a.t_ns);
    for (auto& m : s.mag())
      m.header().stamp_ns(a.t_ns);
    for (auto& m : s.gnss())
      m.header().stamp_ns(a.t_ns);
    for (auto& m : s.gnss_raw())
      m.header().stamp_ns(a.t_ns);
    batch_.samples().push_back(std::move(s));
    ++counter("published");
    if (batch_.samples().size() >= batch_max_) send();
  }

  void send() {
    if (batch_.samples().empty()) return;
    batch_.header().stamp_ns(batch_.samples().back().header().stamp_ns());
    out_.publish(batch_);
    ++counter("batches");
    batch_.samples().clear();
  }

  void report() {
    bool silent = false;
    std::string which;
    for (int k = 0; k < kStreamCount; ++k) {
      if (id_[k] < 0) continue;
      const auto& c = merger_->counters(id_[k]);
      const std::string n = kStreams[k];
      counter(n + "_accepted") = static_cast<int64_t>(c.accepted);
      counter(n + "_reordered") = static_cast<int64_t>(c.reordered);
      counter(n + "_duplicate") = static_cast<int64_t>(c.duplicate);
      counter(n + "_late") = static_cast<int64_t>(c.late);
      // Jumps refused after they were held (their stream went on from where it was).
      if (const auto r = static_cast<int64_t>(c.far_future);
          r > counter(n + "_far_future") && ++refuted_logged_ <= 20)
        log().warn(n, ": ", r - counter(n + "_far_future"), " sample(s) refused as far future (", r,
                   " so far): stamped ahead of the stream's time and not followed by it (its "
                   "real samples went on from where they were, or the other streams never "
                   "reached them): a bad stamp or a forged one");
      counter(n + "_far_future") = static_cast<int64_t>(c.far_future);
      counter(n + "_forward_jumps") = static_cast<int64_t>(c.forward_jumps);
      counter(n + "_jump_held") = static_cast<int64_t>(c.held);
      counter(n + "_backwards") = static_cast<int64_t>(c.backwards);
      counter(n + "_silent") = c.silent ? 1 : 0;
      counter(n + "_ended") = c.ended ? 1 : 0;
      const auto& a = aligner_->counters(id_[k]);
      counter(n + "_interpolated") = static_cast<int64_t>(a.interpolated);
      counter(n + "_align_gap") = static_cast<int64_t>(a.gap);
      counter(n + "_unaligned") = static_cast<int64_t>(a.unaligned);
      if (c.silent && c.accepted > 0) {
        silent = true;
        which += (which.empty() ? "" : ", ") + n;
      }
    }
    counter("pending") = static_cast<int64_t>(merger_->pending() + aligner_->waiting());
    if (silent)
      setHealth(runtime::HealthStatus::kDegraded, "silent: " + which);
    else
      setHealth(runtime::HealthStatus::kOk);
  }

  std::optional<time::WatermarkMerger<msg::SyncedSample>> merger_;
  std::optional<time::Aligner<msg::SyncedSample>> aligner_;
  runtime::Publisher<msg::SyncedBatch> out_;
  msg::SyncedBatch batch_;  // the samples of the current release, not yet sent
  std::size_t batch_max_ = 1;
  uint64_t sample_seq_ = 0;
  int id_[kStreamCount] = {-1, -1, -1, -1};
  int64_t offset_ns_[kStreamCount] = {0, 0, 0, 0};
  sensors::SampleLimits limits_;
  int invalid_logged_ = 0, timing_logged_ = 0, refuted_logged_ = 0;
  std::string held_;
  bool ran_ = false;
  std::atomic<bool> settled_{true};  // release(): for the node's main thread
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Synchronizer;
FUSION_REGISTER_COMPONENT("synchronizer", Synchronizer)
