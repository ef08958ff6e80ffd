#pragma once
// The runtime side of one component instance (Component forwards to it, component.cpp; the
// Node owns one per component, node.cpp): its readers and writers on the node's participant, its
// strand, timers, heartbeat, health, counters and problems. Nothing outside core/runtime/src
// includes it.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <stdexcept>

#include "fusion/runtime/node.hpp"

namespace fusion::runtime {

namespace host_detail {

// Counts every sample a component writes into the node's activity counter (Node::activity()).
// Counts the component's writes (activity, for --idle) and keeps the newest sample time it
// published: the heartbeat reports it as `data_time_ns`, the data time the component is at
// (how a restarted driver finds where the running vehicle is, StreamDriver).
class CountingWriter : public TopicWriter {
 public:
  CountingWriter(std::unique_ptr<TopicWriter> w, std::atomic<int64_t>& activity,
                 HeaderAccessor header, std::atomic<int64_t>& newest)
      : w_(std::move(w)), activity_(activity), header_(header), newest_(newest) {}
  bool write(const void* sample) override {
    activity_.fetch_add(1, std::memory_order_relaxed);
    const int64_t t = header_(sample).stamp_ns;
    int64_t cur = newest_.load(std::memory_order_relaxed);
    while (t > cur && !newest_.compare_exchange_weak(cur, t, std::memory_order_relaxed)) {
    }
    return w_->write(sample);
  }
  bool waitForAcknowledgments(int64_t timeout_ns) override {
    return w_->waitForAcknowledgments(timeout_ns);
  }
  int matchedReaders() const override { return w_->matchedReaders(); }
  const std::string& topic() const override { return w_->topic(); }
  int historyDepth() const override { return w_->historyDepth(); }
  void close() override { w_->close(); }
  Guid guid() const override { return w_->guid(); }

 private:
  std::unique_ptr<TopicWriter> w_;
  std::atomic<int64_t>& activity_;
  HeaderAccessor header_;
  std::atomic<int64_t>& newest_;
};

}  // namespace host_detail

// The runtime side of one component instance.
class ComponentHost {
 public:
  ComponentHost(const ComponentConfig& config, const LaunchConfig& launch, const std::string& node,
                Participant& participant, TimerService& timers, Executor& executor,
                const Clock& clock, std::atomic<int64_t>& activity, bool rejoining)
      : config_(config),
        launch_(launch),
        vehicle_(launch.vehicle),
        participant_(participant),
        timers_(timers),
        clock_(clock),
        activity_(activity),
        rejoining_(rejoining),
        node_(node),
        log_(node + "/" + config.name),
        strand_([this](const char* what) { onCallbackError(what); },
                StrandOptions{/*held=*/true, config.queue_limit, config.name, &executor}) {}

  ~ComponentHost() { teardown(); }

  void create() {
    const ComponentSpec* spec = ComponentRegistry::instance().find(config_.type);
    if (!spec) throw std::runtime_error("component type '" + config_.type + "' is not registered");
    component_ = spec->factory();
    component_->host_ = this;
  }

  void configure() {
    component_->configure();
    if (config_.heartbeat_period_s > 0) {
      heartbeat_ = participant_.createWriter(
          config_.heartbeat_topic, WireTraits<msg::Heartbeat>::name, defaultQos(QosRole::kHealth));
      timer_ids_.push_back(timers_.every(static_cast<int64_t>(config_.heartbeat_period_s * 1e9),
                                         strand_, [this] { publishHeartbeat(); }));
    }
  }

  void start() {
    strand_.release();
    component_->start();
    // The first heartbeat at once (then every period): it says the component is up, which the
    // drivers of other nodes wait for before they stream (components/common/DRIVERS.md).
    if (heartbeat_) strand_.post([this] { publishHeartbeat(); });
  }

  void stop() {
    for (auto id : timer_ids_)
      timers_.cancel(id);
    timer_ids_.clear();
    strand_.close();
    if (component_ && !stopped_) {
      stopped_ = true;
      try {
        component_->stop();
      } catch (const std::exception& e) {
        log_.error("stop() threw: ", e.what());
      }
    }
  }

  void teardown() {
    stop();
    matched_.clear();
    readers_.clear();
    {
      std::lock_guard<std::mutex> lock(writers_mutex_);
      writers_.clear();
    }
    heartbeat_.reset();
    component_.reset();
  }

  std::shared_ptr<TopicWriter> writer(const std::string& role, const char* type_name) {
    const TopicBinding& b = binding(role, type_name, Direction::kPublish);
    auto w = std::make_shared<host_detail::CountingWriter>(
        participant_.createWriter(b.topic, b.type_name, b.qos,
                                  [this, role](const TopicEvent& e) { postEvent(role, e); }),
        activity_, headerAccessor(b.type_name), newest_published_);
    {
      std::lock_guard<std::mutex> lock(writers_mutex_);
      writers_.push_back(w);
    }
    matched_[role] = [w] { return w->matchedReaders(); };
    return w;
  }

  // The GUIDs of the component's DDS readers and writers (its heartbeat's included): what a
  // ROS 2 node of this name holds (ros_discovery_info).
  void entities(std::vector<Guid>* readers, std::vector<Guid>* writers) const {
    for (const auto& r : readers_)
      readers->push_back(r->guid());
    std::lock_guard<std::mutex> lock(writers_mutex_);
    for (const auto& w : writers_)
      writers->push_back(w->guid());
    if (heartbeat_) writers->push_back(heartbeat_->guid());
  }

  // Topics of this component's writers with samples a matched reader has not acknowledged.
  std::vector<std::string> unacknowledged() const {
    std::vector<std::string> out;
    std::lock_guard<std::mutex> lock(writers_mutex_);
    for (const auto& w : writers_)
      if (w->matchedReaders() > 0 && !w->waitForAcknowledgments(0)) out.push_back(w->topic());
    return out;
  }

  void reader(const std::string& role, const char* type_name,
              std::function<void(const void*)> callback) {
    const TopicBinding& b = binding(role, type_name, Direction::kSubscribe);
    topicReader(role, b.topic, b.type_name, b.qos, std::move(callback));
  }
  void topicReader(const std::string& role, const std::string& topic, const std::string& type_name,
                   const QosSettings& qos, std::function<void(const void*)> callback) {
    // Only the launch file's publishers of the topic are listened to: a sample whose header names
    // another source (another vehicle on the domain, a stray program, an intruder) is refused
    // and counted. A topic no component of the file publishes is fed from outside: any source.
    auto in = std::make_shared<Inbound>();
    in->callback = std::move(callback);
    in->from = publishersOf(launch_, topic);
    // Data that a component of another node, or a program outside the file, sends: its end
    // (every writer gone) is part of Node::complete. Heartbeats are not data; nor are commands
    // (the master's resets answer the local's own states; a filter waiting for one is not
    // settled).
    std::shared_ptr<DataInput> input;
    if (type_name != WireTraits<msg::Heartbeat>::name &&
        type_name != WireTraits<msg::FusionCommand>::name) {
      input = std::make_shared<DataInput>();
      const NodeConfig* mine = launch_.node(node_);
      input->outside = in->from.empty();
      for (const auto& f : in->from)
        input->outside = input->outside || !mine ||
                         std::find(mine->components.begin(), mine->components.end(), f) ==
                             mine->components.end();
    }
    in->header = headerAccessor(type_name);
    in->role = role;
    in->topic = topic;
    readers_.push_back(participant_.createReader(
        topic, type_name, qos,
        [this, in, data = type_name != WireTraits<msg::Heartbeat>::name](SampleHandle s) {
          // Heartbeats (a driver listens to the other nodes') are not data: a node that hears
          // them is still idle (`fusion launch --idle`).
          if (data) activity_.fetch_add(1, std::memory_order_relaxed);
          strand_.post([this, in, s] {
            // A ROS 2 message names no writer (source nullptr): its topic is checked by the
            // component (frame_id, stamps), and a secured vehicle by its permissions.
            const std::string* src = in->header(s.get()).source;
            if (!in->from.empty() && src &&
                std::find(in->from.begin(), in->from.end(), *src) == in->from.end()) {
              refuseSource(*in, *src);
              return;
            }
            in->callback(s.get());
          });
        },
        [this, role, input](const TopicEvent& e) {
          if (input && e.kind == TopicEvent::Kind::kMatched) input->matched_once = true;
          postEvent(role, e);
        },
        qos.reliable ? pausingFlow() : droppingFlow(in)));
    TopicReader* r = readers_.back().get();
    if (input) {
      input->reader = r;
      inputs_.push_back(input);
    }
    matched_[role] = [r] { return r->matchedWriters(); };
  }

  struct Inbound {
    std::function<void(const void*)> callback;
    std::vector<std::string> from;  // the launch file's publishers of the topic
    HeaderAccessor header;
    std::string role, topic;
    std::atomic<int64_t> dropped{0};        // best effort: samples dropped, the queue full
    std::atomic<bool> drop_reported{true};  // no report task queued
  };

  // Reliable topics: a full queue pauses a reader fed by a DDS receive thread, and the node's
  // executor takes the rest once the strand has worked down to the resume task (strand.hpp).
  // Nothing is lost: the reader's keep-all history refuses, and the writer resends.
  ReaderFlow pausingFlow() {
    return ReaderFlow{[this] { return strand_.admit(); },
                      [this, slot = readers_.size()] {
                        strand_.post([this, slot] { readers_[slot]->resume(); });
                      },
                      {}};
  }
  // Best-effort topics (a live sensor whose writer never waits): a sample from another process
  // that finds the queue full is dropped and counted as <role>_dropped_queue_full. Pausing would
  // not hold such a writer back: the reader's keep-last history would replace its oldest unread
  // sample, uncounted. In-process delivery is as for reliable topics: the publishing thread (a
  // driver's, ours) waits for room after its write. At most one report task per reader is
  // queued at a time, so a burst of drops adds one task, not one per drop.
  ReaderFlow droppingFlow(const std::shared_ptr<Inbound>& in) {
    return ReaderFlow{[this] { return strand_.admit(); },
                      {},
                      [this, in] {
                        in->dropped.fetch_add(1, std::memory_order_relaxed);
                        if (in->drop_reported.exchange(false))
                          strand_.post([this, in] {
                            in->drop_reported.store(true);
                            reportDrops(*in);
                          });
                      }};
  }
  // In the strand.
  void reportDrops(const Inbound& in) {
    int64_t& c = counters_[in.role + "_dropped_queue_full"];
    const int64_t before = c;
    c = in.dropped.load(std::memory_order_relaxed);
    // The first 5 reports, then one per 1000 samples dropped.
    if (++drop_reports_ <= 5 || c / 1000 != before / 1000)
      log_.warn(in.role, ": dropped samples, the component's queue full (", c,
                " so far, queue_limit ", config_.queue_limit,
                "): it cannot keep up with its best-effort input; a reliable topic would hold "
                "its writer back instead");
  }

  // In the strand. Logged for the first 10 samples of each component, then counted only.
  void refuseSource(const Inbound& in, const std::string& src) {
    ++counters_[in.role + "_rejected_unknown_source"];
    if (++foreign_logged_ > 10) return;
    std::string who;
    for (const auto& f : in.from)
      who += (who.empty() ? "" : ", ") + f;
    log_.warn("refused a sample on ", in.topic, " from '", src, "': in ", launch_.file, " only ",
              who, " publish", in.from.size() == 1 ? "es" : "",
              " it (another vehicle or program on DDS "
              "domain ",
              participant_.domain(),
              "? give each vehicle its own `domain`, or a "
              "`security:` block)",
              foreign_logged_ == 10 ? "; no more of these are logged" : "");
  }

  TimerService::Id every(double period_s, std::function<void()> cb) {
    if (!(period_s > 0)) throw std::invalid_argument(config_.name + ": timer period must be > 0 s");
    const auto id = timers_.every(static_cast<int64_t>(period_s * 1e9), strand_, std::move(cb));
    timer_ids_.push_back(id);
    return id;
  }
  void cancel(TimerService::Id id) { timers_.cancel(id); }

  int matched(const std::string& role) const {
    auto it = matched_.find(role);
    return it == matched_.end() ? -1 : it->second();
  }
  const ComponentConfig& config() const { return config_; }
  const LaunchConfig& launch() const { return launch_; }
  bool rejoining() const { return rejoining_; }
  const std::string& vehicle() const { return vehicle_; }
  const Clock& clock() const { return clock_; }
  const Logger& log() const { return log_; }
  Component* component() { return component_.get(); }
  const Component* component() const { return component_.get(); }
  bool busy() const { return strand_.busy(); }
  /// Data inputs from outside the node: whether one of them has ended (its writers matched
  /// once and are all gone now), and whether none is still live (matched now). An input whose
  /// writer never appeared (a topic its publisher does not write in this configuration, such
  /// as raw GNSS from a simulated receiver) does not hold the end.
  bool externalInputEnded() const {
    for (const auto& e : inputs_)
      if (e->outside && e->matched_once.load() && e->reader->matchedWriters() == 0) return true;
    return false;
  }
  /// The component's end, before its node's: it has data inputs, all of them have ended (their
  /// writers matched once and are all gone, in this process or another), it is settled, with no
  /// work queued, and every reader acknowledged what it wrote. Then its writers are deleted
  /// (closeWriters), so that its readers see its end at once: the end travels from component to
  /// component, also round a cycle of processes (nav_now and the recorder beside the sensors
  /// read the master's estimates), where waiting for a whole node to end would wait for itself.
  bool finished() const {
    if (closed_ || inputs_.empty() || !component_ || busy() || component_->streaming() ||
        !component_->settled())
      return false;
    bool matched = false;
    for (const auto& in : inputs_) {
      // A writer that vanished (its participant dropped) did not end the input: no end to pass on.
      if (in->reader->matchedWriters() > 0 || in->reader->writersLost() > 0) return false;
      matched = matched || in->matched_once.load();
    }
    if (!matched) return false;
    std::lock_guard<std::mutex> lock(writers_mutex_);
    for (const auto& w : writers_)
      if (w->matchedReaders() > 0 && !w->waitForAcknowledgments(0)) return false;
    return true;
  }
  /// Deletes the component's data writers on its own strand (no publish() runs meanwhile);
  /// publishing afterwards fails, counted by the writer's caller as for a closed stream.
  void closeWriters() {
    if (closed_) return;
    closed_ = true;
    strand_.post([this] {
      std::lock_guard<std::mutex> lock(writers_mutex_);
      for (const auto& w : writers_)
        w->close();
    });
  }
  bool externalInputsLive() const {
    for (const auto& e : inputs_)
      if (e->outside && e->reader->matchedWriters() > 0) return true;
    return false;
  }
  /// The data inputs from outside the node: their topics, by state.
  void inputStates(std::vector<std::string>* live, std::vector<std::string>* lost,
                   std::vector<std::string>* never) const {
    for (const auto& e : inputs_) {
      if (!e->outside) continue;
      const std::string what = config_.name + " <- " + e->reader->topic();
      if (e->reader->matchedWriters() > 0) {
        if (live) live->push_back(what);
      } else if (e->matched_once.load() && e->reader->writersLost() > 0) {
        if (lost) lost->push_back(what);
      } else if (!e->matched_once.load()) {
        if (never) never->push_back(what);
      }
    }
  }
  int64_t& counter(const std::string& name) { return counters_[name]; }
  double cpuSeconds() const { return strand_.cpuSeconds(); }
  std::size_t callbacksQueued() const { return strand_.queued(); }
  void setHealth(HealthStatus s, std::string m) {
    status_ = s;
    message_ = std::move(m);
  }
  void setProblem(const std::string& key, const std::string& text) {
    auto it = problems_.find(key);
    if (it != problems_.end() && it->second.text == text) return;
    problems_[key] = {text, std::chrono::steady_clock::now()};
    log_.warn(text);
  }
  void clearProblem(const std::string& key) {
    if (problems_.erase(key)) log_.info("resolved: ", key);
  }
  std::vector<std::string> problems() const {
    std::vector<std::string> out;
    for (const auto& [k, p] : problems_)
      out.push_back(config_.name + ": " + p.text);
    return out;
  }

  /// The inputs this component refused or dropped over the run, from its counters (every
  /// counter named *rejected*, *_late, *_far_future, *_backwards, *_duplicate, *_invalid,
  /// *_samples_lost, *_dropped_queue_full, epochs_without_fix, raim_failed with a non-zero
  /// value): "instance: name N,
  /// name N", or "".
  std::string rejectionSummary() const {
    static const char* kMarks[] = {
        "rejected", "_late",         "_far_future",         "_backwards",         "_duplicate",
        "_invalid", "_samples_lost", "_dropped_queue_full", "epochs_without_fix", "raim_failed"};
    std::string line;
    for (const auto& [k, v] : counters_) {
      if (v <= 0) continue;
      bool match = false;
      for (const char* m : kMarks)
        match = match || k.find(m) != std::string::npos;
      if (match) line += (line.empty() ? "" : ", ") + k + " " + std::to_string(v);
    }
    return line.empty() ? line : config_.name + ": " + line;
  }

 private:
  const TopicBinding& binding(const std::string& role, const char* type_name, Direction dir) {
    const TopicBinding* b = config_.topic(role);
    if (!b)
      throw std::logic_error(config_.name + " (" + config_.type + "): topic role '" + role +
                             "' is not declared in its describe()");
    if (b->type_name != type_name || b->direction != dir)
      throw std::logic_error(config_.name + ": role '" + role + "' is declared as " +
                             (b->direction == Direction::kPublish ? "published " : "subscribed ") +
                             b->type_name + ", but the code uses it as " +
                             (dir == Direction::kPublish ? "published " : "subscribed ") +
                             type_name);
    return *b;
  }

  void postEvent(const std::string& role, const TopicEvent& e) {
    if (e.kind == TopicEvent::Kind::kUndecodable) {  // the runtime's, not the component's
      strand_.post([this, role, e] {
        ++counters_[role + "_rejected_undecodable"];
        if (e.total <= 5 || e.total % 10000 == 0)
          log_.warn("dropped an undecodable sample on ", role, " (", e.total,
                    " so far): its payload is not a well-formed ", config_.name,
                    " input (a foreign program, a different IDL version, or an attack)");
      });
      return;
    }
    strand_.post([this, role, e] { component_->onTopicEvent(role, e); });
  }

  void onCallbackError(const char* what) {
    ++counters_["callback_exceptions"];
    status_ = HealthStatus::kDegraded;
    message_ = std::string("callback threw: ") + what;
    log_.error("callback threw: ", what);
  }

  void publishHeartbeat() {
    const auto now = std::chrono::steady_clock::now();
    for (auto& [k, p] : problems_)
      if (now - p.logged >= std::chrono::minutes(1)) {
        p.logged = now;
        log_.warn("still: ", p.text);
      }
    msg::Heartbeat hb;
    hb.header().stamp_ns(clock_.now_ns());
    hb.header().seq(heartbeat_seq_++);
    hb.header().source(config_.name);
    hb.instance(config_.name);
    hb.component_type(config_.type);
    hb.status(static_cast<uint8_t>(status_));
    std::string m = message_;
    for (const auto& [k, p] : problems_)
      m += (m.empty() ? "" : "; ") + p.text;
    hb.message(m);
    for (const auto& [k, v] : counters_) {
      hb.counter_names().push_back(k);
      hb.counter_values().push_back(v);
    }
    if (const int64_t t = newest_published_.load(std::memory_order_relaxed); t != INT64_MIN) {
      hb.counter_names().push_back("data_time_ns");
      hb.counter_values().push_back(t);
    }
    heartbeat_->write(&hb);
  }

  const ComponentConfig& config_;
  const LaunchConfig& launch_;
  std::string vehicle_;
  Participant& participant_;
  TimerService& timers_;
  const Clock& clock_;
  std::atomic<int64_t>& activity_;
  bool rejoining_;
  std::string node_;
  Logger log_;
  Strand strand_;
  std::unique_ptr<Component> component_;
  mutable std::mutex writers_mutex_;  // the supervisor's thread asks unacknowledged()
  std::vector<std::shared_ptr<TopicWriter>> writers_;
  std::vector<std::unique_ptr<TopicReader>> readers_;
  std::unique_ptr<TopicWriter> heartbeat_;
  std::vector<TimerService::Id> timer_ids_;
  std::map<std::string, std::function<int()>> matched_;
  std::map<std::string, int64_t> counters_;
  int drop_reports_ = 0;
  struct DataInput {
    TopicReader* reader = nullptr;
    bool outside = false;                   // fed by another node or a program outside the file
    std::atomic<bool> matched_once{false};  // set on a DDS thread
  };
  std::vector<std::shared_ptr<DataInput>> inputs_;  // every data input; built while configuring
  bool closed_ = false;                             // closeWriters() (the node's thread)
  int foreign_logged_ = 0;
  std::atomic<int64_t> newest_published_{INT64_MIN};  // the newest sample time written
  HealthStatus status_ = HealthStatus::kOk;
  std::string message_;
  struct Problem {
    std::string text;
    std::chrono::steady_clock::time_point logged;
  };
  std::map<std::string, Problem> problems_;
  uint64_t heartbeat_seq_ = 0;
  bool stopped_ = false;
};

}  // namespace fusion::runtime
