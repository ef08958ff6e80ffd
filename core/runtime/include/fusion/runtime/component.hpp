#pragma once
// The base of every component: configure -> start -> stop, with parameters, typed publishers
// and subscriptions, timers, the runtime clock, health, and a logger tagged with its name.
//
// Every callback of a component (samples, topic events, timers) runs on the component's strand:
// never two at once, so component code needs no locks. A callback may publish; a sample that
// comes back to the same component is queued, not delivered re-entrantly.
//
// How to write one (see components/example_ticker for the documented example):
//   class Relay : public fusion::runtime::Component {
//    public:
//     static fusion::runtime::ComponentSpec describe();  // params and topics
//     void configure() override {                        // read params, make pubs/subs/timers
//       out_ = advertise<fusion::msg::Imu>("out");
//       subscribe<fusion::msg::Imu>("in", [this](const fusion::msg::Imu& m) { ... });
//     }
//   };
//   FUSION_REGISTER_COMPONENT("relay", Relay)

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "fusion/runtime/clock.hpp"
#include "fusion/runtime/log.hpp"
#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/qos.hpp"
#include "fusion/runtime/schema.hpp"
#include "fusion/runtime/timer.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::runtime {

enum class HealthStatus : uint8_t { kOk = 0, kDegraded = 1, kFailed = 2 };

/// Exit code of a node, and of `fusion launch`, whose run finished but left lasting problems.
constexpr int kExitProblems = 3;

class ComponentHost;  // the runtime side of a component (node.cpp)
struct LaunchConfig;  // launch.hpp

/// A typed writer bound to one topic role of a component.
template <class T>
class Publisher {
 public:
  Publisher() = default;
  /// Sets the header's seq (per publisher, from 0) and source (the component's instance name),
  /// then writes. The sample time header.stamp_ns is the caller's: sample time, not now. A ROS 2
  /// message goes as it is (its header has neither field).
  bool publish(T& sample) {
    if constexpr (WireTraits<T>::fusion_header) {
      sample.header().seq(seq_++);
      sample.header().source(*source_);
    }
    bool ok;
    {
      // In-process subscribers whose queue this fills hold the caller back here (strand.hpp).
      BackpressureScope scope;
      ok = writer_->write(&sample);
    }
    if (flow_every_ > 0 && ++since_wait_ >= flow_every_) {
      since_wait_ = 0;
      if (!writer_->waitForAcknowledgments(flow_timeout_ns_)) ++flow_timeouts_;
    }
    return ok;
  }
  /// Lossless mode: after every `every` messages (kFlowWindow when `every` <= 0, the default),
  /// or every half the topic's history depth if that is fewer (so that no message a reader has
  /// not received is ever overwritten), wait up to timeout_ns until every matched reader
  /// acknowledged them. Blocks the caller, and so pushes back on whoever feeds it: for replay as
  /// fast as the pipeline takes it. Messages, not the samples a batch carries: what fills a
  /// reader's history and its component's queue is messages (a synchronizer's batch of 128
  /// samples counted as 128 waited every 4 messages: 43x real time at 1 kHz in four processes).
  void flowControl(int every = 0, int64_t timeout_ns = 2'000'000'000) {
    flow_every_ =
        std::min(every <= 0 ? kFlowWindow : every, std::max(1, writer_->historyDepth() / 2));
    flow_timeout_ns_ = timeout_ns;
  }
  /// Each wait costs a round trip across processes: the fewer the faster. But a consumer in
  /// another process whose queue (a component's queue_limit, 1000 by default) fills pauses its
  /// reader, which then acknowledges nothing until it resumes: a window past half that limit
  /// is slower again. The default vehicle in four processes (demo_nodes.yaml, depths 5000 and
  /// 10 000), 2026-12-22: window 48: 37x real time; 240: 63-64x; 480: 66-67x; 960: 66x; 2500
  /// and 5000 (half the depths): 49-53x, and 40 % more CPU.
  static constexpr int kFlowWindow = 500;
  /// Waits for the acknowledgment of everything written (end of a stream).
  bool drain(int64_t timeout_ns) { return writer_ && writer_->waitForAcknowledgments(timeout_ns); }
  /// The end of the stream: drains (up to timeout_ns), then deletes the DDS writer, so that its
  /// readers see it unmatched and stop waiting for it. publish() fails afterwards.
  bool close(int64_t timeout_ns) {
    if (!writer_) return false;
    const bool drained = writer_->waitForAcknowledgments(timeout_ns);
    writer_->close();
    return drained;
  }
  /// Waits that ran into their timeout (a reader that stopped acknowledging).
  uint64_t flowTimeouts() const { return flow_timeouts_; }
  int matched() const { return writer_ ? writer_->matchedReaders() : 0; }
  const std::string& topic() const { return writer_->topic(); }
  explicit operator bool() const { return writer_ != nullptr; }

 private:
  friend class Component;
  Publisher(std::shared_ptr<TopicWriter> w, const std::string* source)
      : writer_(std::move(w)), source_(source) {}
  std::shared_ptr<TopicWriter> writer_;
  const std::string* source_ = nullptr;
  uint64_t seq_ = 0;
  int flow_every_ = 0, since_wait_ = 0;
  int64_t flow_timeout_ns_ = 0;
  uint64_t flow_timeouts_ = 0;
};

class Component {
 public:
  virtual ~Component();
  /// Reads parameters, creates publishers, subscriptions and timers. Throw to refuse to start
  /// (the node reports the component, the exception and stops).
  virtual void configure() = 0;
  /// Called once every component of the node is configured.
  virtual void start() {}
  /// Called before the component's topics are torn down; no callback runs after it.
  virtual void stop() {}
  /// True while a source component still has data to produce or deliver (a driver streaming, or
  /// waiting for its readers' acknowledgments at the end): `fusion launch --idle` never ends a
  /// node while one of its components says so. Called from the node's main thread: use atomics.
  virtual bool streaming() const { return false; }
  /// A source whose data ends by itself: a driver replaying a log or a simulation. A node
  /// with one, whose sources have all ended, can finish as soon as its work is done
  /// (Node::complete()) instead of after `--idle` seconds of silence.
  virtual bool finiteSource() const { return false; }
  /// False while the component holds input back that only a wall-clock wait would release (a
  /// synchronizer's samples waiting for a silent source, a filter waiting for its master's
  /// command): Node::complete() waits for it. Called from the node's main thread: use atomics.
  virtual bool settled() const { return true; }
  /// A topic endpoint event (matched, deadline missed, liveliness lost...). The default counts
  /// it in the heartbeat and logs deadline and liveliness problems as warnings.
  virtual void onTopicEvent(const std::string& role, const TopicEvent& event);

  const std::string& name() const;
  const std::string& vehicle() const;

 protected:
  const Params& params() const;
  /// The whole launch configuration this component was started from (the recorder stores it).
  const LaunchConfig& launchConfig() const;
  /// True when this node joins a vehicle that is already running (NodeOptions::rejoin: a
  /// respawn by `fusion launch`, or `--node NAME --rejoin`).
  bool rejoining() const;
  const Clock& clock() const;
  const Logger& log() const;

  template <class T>
  Publisher<T> advertise(const std::string& role) {
    return Publisher<T>(makeWriter(role, WireTraits<T>::name), &name());
  }

  /// callback(const T&) runs on the component's strand.
  template <class T, class F>
  void subscribe(const std::string& role, F&& callback) {
    makeReader(role, WireTraits<T>::name,
               [cb = std::forward<F>(callback)](const void* p) { cb(*static_cast<const T*>(p)); });
  }

  /// Subscribes to a topic by its resolved name, outside the declared roles: for components whose
  /// topics are data, not wiring (the recorder). The caller must use the type the topic's
  /// publishers use (check it against launchConfig()); callback(const T&) runs on the strand.
  template <class T, class F>
  void subscribeTopic(const std::string& topic, const QosSettings& qos, F&& callback) {
    makeTopicReader(
        topic, WireTraits<T>::name, qos,
        [cb = std::forward<F>(callback)](const void* p) { cb(*static_cast<const T*>(p)); });
  }

  /// The same for a topic whose type is known only by name at run time (a viewer of every
  /// topic): callback(const void*) gets a sample of that wire type (wire_schema.hpp
  /// serializes it).
  void subscribeTopicOfType(const std::string& topic, const std::string& type_name,
                            const QosSettings& qos, std::function<void(const void*)> callback) {
    makeTopicReader(topic, type_name.c_str(), qos, std::move(callback));
  }

  /// A periodic callback on the component's strand, every period_s of runtime clock.
  TimerService::Id every(double period_s, std::function<void()> callback);
  void cancelTimer(TimerService::Id id);

  /// Health reported in the component's heartbeat.
  void setHealth(HealthStatus status, std::string message = {});
  /// A named counter reported in the heartbeat (created at 0).
  int64_t& counter(const std::string& name);
  /// CPU time this component's callbacks (samples, events, timers) used so far, s: thread time,
  /// accounted per batch of tasks by the node's executor, so it costs no system call per
  /// callback. Up to date when read from a callback, except for the batch that is running.
  double cpuSeconds() const;
  /// Callbacks queued behind the one running now (samples, events, timer ticks): a component
  /// that gathers its output can send it when its input burst is worked off (none queued),
  /// one message for the burst instead of one per input, without adding latency.
  std::size_t callbacksQueued() const;
  /// A lasting problem of this component, under a key (a filter that has not aligned, a local
  /// never fused, an output that stays empty): logged as a warning when it starts or its text
  /// changes, again every minute of wall time while it lasts, and shown in the heartbeat. One
  /// still set when the node stops (set it in stop() for end-of-run verdicts) gives one summary
  /// line at the end and a non-zero exit of the node and of `fusion launch` (kExitProblems).
  void setProblem(const std::string& key, const std::string& text);
  void clearProblem(const std::string& key);

 private:
  friend class ComponentHost;
  std::shared_ptr<TopicWriter> makeWriter(const std::string& role, const char* type_name);
  void makeReader(const std::string& role, const char* type_name,
                  std::function<void(const void*)> callback);
  void makeTopicReader(const std::string& topic, const char* type_name, const QosSettings& qos,
                       std::function<void(const void*)> callback);
  ComponentHost* host_ = nullptr;
};

}  // namespace fusion::runtime
