// The Node: one process's components on one participant, their start, stop and end.
#include "fusion/runtime/node.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <stdexcept>

#include "component_host.hpp"

namespace fusion::runtime {

Node::Node(LaunchConfig config, std::string node_name, NodeOptions options)
    : config_(std::move(config)),
      name_(std::move(node_name)),
      clock_(options.clock ? options.clock : &wall_clock_),
      rejoin_(options.rejoin) {
  if (!config_.node(name_)) {
    std::string known;
    for (const auto& n : config_.nodes)
      known += (known.empty() ? "" : ", ") + n.name;
    throw std::runtime_error("launch file " + config_.file + " has no node '" + name_ +
                             "' (nodes: " + known + ")");
  }
}

Node::~Node() {
  stop();
}

void Node::start() {
  if (started_) return;
  const NodeConfig& nc = *config_.node(name_);
  // FUSION_LOG_LEVEL, when set, wins over the launch file (as FUSION_DOMAIN_ID does).
  if (!std::getenv("FUSION_LOG_LEVEL")) setLogLevel(parseLogLevel(config_.log_level));
  participant_ =
      std::make_unique<Participant>(config_.domain, nc.transport, config_.vehicle + "/" + name_);
  timers_ = std::make_unique<TimerService>(*clock_);
  executor_ = std::make_unique<Executor>(config_.vehicle + "/" + name_, nc.threads);
  started_ = true;
  for (const auto& instance : nc.components) {
    const ComponentConfig& cc = config_.components.at(instance);
    hosts_.push_back(std::make_unique<ComponentHost>(cc, config_, name_, *participant_, *timers_,
                                                     *executor_, *clock_, activity_, rejoin_));
    ComponentHost& h = *hosts_.back();
    try {
      h.create();
      h.configure();
    } catch (const std::exception& e) {
      const std::string what =
          "component '" + instance + "' (" + h.config().type + ") failed to configure: " + e.what();
      stop();
      throw std::runtime_error(what);
    }
  }
  for (auto& h : hosts_) {
    try {
      h->start();
    } catch (const std::exception& e) {
      const std::string what = "component '" + h->config().name + "' failed to start: " + e.what();
      stop();
      throw std::runtime_error(what);
    }
  }
  announceRos2Nodes();
}

// A vehicle that speaks ROS 2 shows its components as ROS 2 nodes, as a ROS 2 participant does
// (rmw_dds_common): one ParticipantEntitiesInfo per participant on ros_discovery_info, each
// component a node /<vehicle>/<instance> with the GUIDs of its readers and writers; `ros2 node
// list` reads it. Reliable, transient local, keep-last 1, as rmw_dds_common's.
void Node::announceRos2Nodes() {
  if (!usesRos2(config_)) return;
  auto gid = [](const Guid& g) {
    rmw_dds_common::msg::Gid x;
    std::array<uint8_t, 24> d{};
    std::copy(g.begin(), g.end(), d.begin());
    x.data(d);
    return x;
  };
  rmw_dds_common::msg::ParticipantEntitiesInfo info;
  info.gid(gid(participant_->guid()));
  for (const auto& h : hosts_) {
    rmw_dds_common::msg::NodeEntitiesInfo n;
    n.node_namespace("/" + config_.vehicle);
    n.node_name(h->config().name);
    std::vector<Guid> readers, writers;
    h->entities(&readers, &writers);
    for (const auto& r : readers)
      n.reader_gid_seq().push_back(gid(r));
    for (const auto& w : writers)
      n.writer_gid_seq().push_back(gid(w));
    info.node_entities_info_seq().push_back(n);
  }
  ros_discovery_ = participant_->createWriter(
      kRos2DiscoveryTopic, WireTraits<rmw_dds_common::msg::ParticipantEntitiesInfo>::name,
      defaultQos(QosRole::kHealth));
  ros_discovery_->write(&info);
}

// Stops every component (no callback runs after) and keeps their end-of-run verdicts: the
// lasting problems and what each refused or dropped.
void Node::stopComponents() {
  for (auto& h : hosts_)
    h->stop();
  for (auto& h : hosts_)
    for (auto& p : h->problems())
      problems_.push_back(std::move(p));
  // End-of-run summary: every input refused or dropped, by component and reason.
  rejections_.clear();
  for (auto& h : hosts_)
    if (std::string r = h->rejectionSummary(); !r.empty()) rejections_.push_back(std::move(r));
  const Logger log(config_.vehicle + "/" + name_);
  for (const auto& r : rejections_)
    log.warn("inputs refused or dropped over the run: ", r);
}

void Node::stop() {
  if (!started_) return;
  started_ = false;
  stopComponents();
  hosts_.clear();  // readers, writers and components go before the participant
  ros_discovery_.reset();
  executor_.reset();
  timers_.reset();
  participant_.reset();
}

void Node::abandon() {
  if (!started_) return;
  started_ = false;
  stopComponents();
  // The DDS entities stay as they are, on purpose: deleting the writers would tell their readers
  // that the streams ended. The process exits next, and its peers see its participant dropped
  // at the end of its lease: the cut travels on as a cut (each reader's own problem).
  for (auto& h : hosts_)
    (void)h.release();
  hosts_.clear();
  (void)executor_.release();
  (void)timers_.release();
  (void)ros_discovery_.release();
  (void)participant_.release();
}

int Node::matched(const std::string& instance, const std::string& role) const {
  for (const auto& h : hosts_)
    if (h->config().name == instance) return h->matched(role);
  return -1;
}

bool Node::complete() const {
  // An outside input whose writers went away because their participant was dropped (crashed,
  // killed, cut off by the network) did not end: it may be respawned or reconnect, and if it
  // does not, that is a problem (Node::inputs), never the end of the data.
  bool ends = false;  // something whose end is the node's: a finite source, or an outside input
  for (const auto& h : hosts_) {
    const Component* c = h->component();
    if (!c || h->busy() || h->externalInputsLive() || c->streaming() || !c->settled()) return false;
    std::vector<std::string> lost;
    h->inputStates(nullptr, &lost, nullptr);
    if (!lost.empty()) return false;
    ends = ends || c->finiteSource() || h->externalInputEnded();
  }
  return ends;
}

Node::Inputs Node::inputs() const {
  Inputs in;
  for (const auto& h : hosts_)
    h->inputStates(&in.live, &in.lost, &in.never);
  return in;
}

int Node::closeFinished() {
  int n = 0;
  for (auto& h : hosts_)
    if (h->finished()) {
      h->log().info(
          "its inputs ended and its work is done: its writers are closed, its end "
          "travels on");
      h->closeWriters();
      ++n;
    }
  return n;
}

bool Node::hasFiniteSourceStreaming() const {
  for (const auto& h : hosts_)
    if (const Component* c = h->component(); c && c->finiteSource() && c->streaming()) return true;
  return false;
}

bool Node::streaming() const {
  for (const auto& h : hosts_)
    if (const Component* c = h->component(); (c && c->streaming()) || h->busy()) return true;
  return false;
}

std::vector<std::string> Node::unacknowledged() const {
  std::vector<std::string> out;
  for (const auto& h : hosts_)
    for (const auto& t : h->unacknowledged())
      if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  return out;
}

Component* Node::component(const std::string& instance) {
  for (auto& h : hosts_)
    if (h->config().name == instance) return h->component();
  return nullptr;
}

}  // namespace fusion::runtime
