#pragma once
// A node: one process's share of a launch file. It owns the process's participant, a timer
// service, and the node's components, and runs their life cycle:
//   start(): create every component, configure() each (a failure names the component and
//            stops everything), then release their strands and start() each;
//   stop():  cancel timers, close strands (no callback runs after), stop() each, then delete
//            readers, writers, components and finally the participant.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fusion/runtime/clock.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/timer.hpp"

namespace fusion::runtime {

struct NodeOptions {
  const Clock* clock = nullptr;  // default: the wall clock
  /// The node joins a vehicle that is already running (a respawn, or `fusion launch --node N
  /// --rejoin` after a crash): components that need the vehicle's start (a filter's alignment at
  /// rest) may take the running vehicle's state instead (Component::rejoining).
  bool rejoin = false;
};

class Node {
 public:
  Node(LaunchConfig config, std::string node_name, NodeOptions options = {});
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Throws std::runtime_error naming the component that failed, after stopping the others.
  void start();
  void stop();
  /// For a node whose data was cut (an input's writer vanished): stops the components (their
  /// files flushed, their end-of-run problems collected) but leaves every DDS entity as it is, so
  /// that no reader sees its streams end; the process must exit right after (_exit), and its
  /// peers see its participant dropped, a cut as well.
  void abandon();

  const std::string& name() const { return name_; }
  const LaunchConfig& config() const { return config_; }
  const Clock& clock() const { return *clock_; }
  TimerService& timers() { return *timers_; }
  Participant& participant() { return *participant_; }
  /// Endpoints matched on a component's topic role (readers of a publisher, writers of a
  /// subscription); -1 for an unknown instance or role. Volatile samples written before both
  /// ends have matched are lost: a driver waits on this before streaming.
  int matched(const std::string& instance, const std::string& role) const;
  /// The running component of that instance name, or nullptr.
  Component* component(const std::string& instance);
  /// Samples the node's components have written or received so far (heartbeats excluded): a
  /// node whose count stops growing has no data left to work on (`fusion launch --idle`).
  int64_t activity() const { return activity_.load(std::memory_order_relaxed); }
  /// True while a component still streams (Component::streaming): not idle, whatever activity().
  bool streaming() const;
  /// True while a finite source (Component::finiteSource: a replay, a simulation) streams.
  bool hasFiniteSourceStreaming() const;
  /// Closes the writers of each component whose inputs ended and whose work is done (its end
  /// travels on before its node's; see Host::finished). Called by the node's supervisor.
  /// Returns how many it closed now.
  int closeFinished();
  /// True when the node's data is through: every finite source (Component::finiteSource) has
  /// ended, no data input from outside the node (another node, a program outside the launch
  /// file; heartbeats and commands do not count) has a writer any more, nothing streams, every
  /// component is settled (Component::settled) and no queue holds work; and the node has a
  /// finite source, or an outside input whose writers came and went, whose end this is.
  /// `fusion launch --idle` then ends the node after a short grace instead of the idle time.
  bool complete() const;
  /// The data inputs from outside the node ("component <- topic"), by the state of their writers:
  /// live (a writer matched), lost (every writer left without its stream ending: its participant
  /// was dropped, so its process was killed, stopped past its lease or cut off), never (no
  /// writer appeared yet). An input whose writers left cleanly (their stream ended) is in none.
  struct Inputs {
    std::vector<std::string> live, lost, never;
  };
  Inputs inputs() const;
  /// The topics on which a writer of the node has samples some matched reliable reader has not
  /// acknowledged yet (a reader in another process still catching up). Deleting such a writer
  /// loses those samples: the idle end (`fusion launch --idle`) waits for this to be empty.
  std::vector<std::string> unacknowledged() const;
  /// After stop(): the lasting problems its components still had ("instance: text"), each one
  /// summary line (Component::setProblem). runNode() exits with kExitProblems when there is one.
  const std::vector<std::string>& problems() const { return problems_; }
  /// After stop(): per component, the inputs it refused or dropped over the run by reason
  /// ("gnss: rejected_implausible 3, rejected_time_jump 1"); also logged as warnings.
  const std::vector<std::string>& rejections() const { return rejections_; }

 private:
  void stopComponents();

  LaunchConfig config_;
  std::string name_;
  WallClock wall_clock_;
  const Clock* clock_;
  bool rejoin_ = false;
  void announceRos2Nodes();
  std::unique_ptr<Participant> participant_;
  std::unique_ptr<TopicWriter> ros_discovery_;  // ros_discovery_info (announceRos2Nodes)
  std::unique_ptr<TimerService> timers_;
  std::unique_ptr<Executor> executor_;  // runs every component's strand (strand.hpp)
  std::vector<std::unique_ptr<ComponentHost>> hosts_;
  bool started_ = false;
  std::atomic<int64_t> activity_{0};
  std::vector<std::string> problems_;
  std::vector<std::string> rejections_;
};

}  // namespace fusion::runtime
