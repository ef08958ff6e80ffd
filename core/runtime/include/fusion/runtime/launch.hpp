#pragma once
// Launch files: a vehicle, its transport, its components (type, parameters, topic remaps) and
// the nodes (processes) they run in. Loading validates everything against the registered
// component schemas before anything starts and reports every problem at once, each as
//   FILE:LINE:COLUMN: KEY.PATH: RULE (got VALUE)
// Format (all keys but `vehicle`, `components` and `nodes` optional):
//
//   vehicle: demo                  # topic prefix, [a-z][a-z0-9_]*
//   domain: 0                      # DDS domain 0..232 (FUSION_DOMAIN_ID overrides it)
//   log_level: info                # debug | info | warn | error
//   transport:                     # default: shared memory + UDP on 127.0.0.1 only
//     shared_memory: true
//     interfaces: [127.0.0.1]      # UDPv4 interface whitelist
//     initial_peers: [127.0.0.1]   # unicast discovery peers
//     discovery_server: ""         # "ip:port" of a Fast DDS discovery server
//   qos:                           # per-topic overrides of the role defaults (qos.hpp)
//     imu: {reliability: best_effort, durability: volatile, history_depth: 10,
//           deadline_ms: 20, liveliness_lease_ms: 500}
//   components:
//     ticker:                      # instance name, [a-z][a-z0-9_]*
//       type: example_ticker       # a registered type (`fusion components`)
//       parameters: {rate_hz: 100} # checked against the type's schema
//       topics: {out: imu}         # role -> topic; relative to the vehicle, or /absolute
//       heartbeat_period_s: 1.0    # 0 disables the heartbeat
//       queue_limit: 1000          # input tasks queued before in-process publishers wait
//   nodes:
//     sensors:                     # one OS process; may run on its own host
//       components: [ticker]
//       respawn: false             # restart when it dies (up to max_respawns times)
//       max_respawns: 3
//       transport: {...}           # per-node override, e.g. this host's interface
//   security:                      # DDS-Security for every node (security.hpp, README)
//     directory: ../security/demo  # what `fusion security init FILE --out DIR` made
//     rtps: encrypt                # every message: none | sign | encrypt
//     protection: {sensor: none, estimate: none, command: none, health: none}  # per topic class
//     discovery: none              # per-endpoint discovery protection
//
// `--set key.path=value` (any number) overrides or adds a value before validation; the value is
// YAML (`--set components.ticker.parameters.rate_hz=50`, `--set nodes.a.respawn=true`).

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/qos.hpp"
#include "fusion/runtime/schema.hpp"

namespace fusion::runtime {

struct ConfigIssue {
  std::string file;  // the launch file, or "--set" for an override
  int line = 0;      // 1-based; 0 when unknown
  int column = 0;
  std::string path;   // key path, e.g. components.ticker.parameters.rate_hz
  std::string rule;   // what is required
  std::string value;  // what was found ("" when absent)
  std::string str() const;
};

class LaunchError : public std::runtime_error {
 public:
  explicit LaunchError(std::vector<ConfigIssue> issues);
  const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

struct TopicBinding {
  std::string role;
  QosRole topic_class = QosRole::kSensor;  // the schema's QoS role: sensor, estimate, ...
  std::string topic;                       // resolved, e.g. "demo/imu"
  std::string type_name;
  Direction direction = Direction::kPublish;
  QosSettings qos;
};

struct ComponentConfig {
  std::string name, type;
  Params params;
  std::map<std::string, bool> param_is_default;
  std::vector<TopicBinding> topics;
  double heartbeat_period_s = 1.0;
  /// Input tasks (samples, timer ticks) queued for the component before an in-process publisher
  /// that feeds it waits for room (strand.hpp, "Backpressure"); 0: no bound.
  std::size_t queue_limit = 1000;
  std::string heartbeat_topic;                     // "<vehicle>/<name>/heartbeat"
  std::vector<std::string> by_name_subscriptions;  // ComponentSpec::subscribes_by_name
  const TopicBinding* topic(const std::string& role) const;
};

struct NodeConfig {
  std::string name;
  std::vector<std::string> components;
  bool respawn = false;
  int max_respawns = 3;
  /// Threads of the node's executor (strand.hpp): its components' callbacks run on up to this
  /// many cores, each component on one at a time. More than one pays where several components
  /// of the node have work at once (filters fed one batch) and cores are free; beside busy
  /// drivers on a small computer, waking a second thread costs more than it gives.
  int threads = 1;
  TransportConfig transport;
};

/// How a topic class's samples travel in a secured vehicle (the governance's data protection).
enum class Protection { kNone, kSign, kEncrypt };
const char* toString(Protection p);

/// The launch file's `security:` block (security.hpp checks its files and makes them).
struct SecurityConfig {
  bool enabled = false;
  std::string directory;     // absolute: the block's `directory`, relative to the launch file
  int line = 0, column = 0;  // of `security.directory`, for messages
  /// Every whole RTPS message between two participants (user data, discovery, liveliness): sign
  /// = tamper-proof (GMAC), encrypt = also secret (AES-GCM). The default, encrypt, protects
  /// everything; see docs/runtime.md for why per-topic protection is not the default.
  Protection rtps = Protection::kEncrypt;
  /// Per topic class (sensor, estimate, command, health), on top of `rtps`: each sample's
  /// submessage and payload signed or encrypted with its writer's own keys. none: authenticated
  /// and access-controlled, protected by `rtps` only.
  std::map<QosRole, Protection> protection = {{QosRole::kSensor, Protection::kNone},
                                              {QosRole::kEstimate, Protection::kNone},
                                              {QosRole::kCommand, Protection::kNone},
                                              {QosRole::kHealth, Protection::kNone}};
  Protection discovery = Protection::kNone;  // endpoint discovery and liveliness, per endpoint
};

struct LaunchConfig {
  std::string file;
  std::string vehicle;
  int domain = 0;
  std::string log_level = "info";
  TransportConfig transport;
  SecurityConfig security;
  std::map<std::string, ComponentConfig> components;
  std::vector<NodeConfig> nodes;
  std::vector<std::string> overrides;  // the --set arguments applied
  std::string effective_yaml;          // the file after overrides, as YAML

  const NodeConfig* node(const std::string& name) const;
  /// Human-readable effective configuration (what `fusion check` prints).
  std::string describe() const;
};

/// Refuses (LaunchError, located) YAML text whose tree would be huge once its aliases are
/// expanded, or nested too deep: a walk of the tree visits an alias's node again at every use,
/// so a few hundred bytes of nested aliases (an "alias bomb") took minutes. The limits: 10^6 nodes
/// expanded, 64 levels. Launch files and scenarios are checked before they are built.
void checkYamlSize(const std::string& yaml, const std::string& name);

/// Loads and validates; throws LaunchError with every problem found.
LaunchConfig loadLaunchFile(const std::string& path, const std::vector<std::string>& sets = {});
/// The same from text (tests); `name` stands in for the file name in messages.
LaunchConfig loadLaunchString(const std::string& yaml, const std::string& name,
                              const std::vector<std::string>& sets = {});

/// True when every component of `cfg` that publishes `topic` is a driver replaying as fast as
/// possible (a `speed` parameter of 0), and there is one: the stream is paced by the data, not by
/// a clock, so how far it runs ahead of other streams is a matter of threads (the synchronizer
/// waits for it while its writer lives; nav_now applies fused estimates at a fixed data lag).
bool dataPaced(const LaunchConfig& cfg, const std::string& topic);
/// The instances that publish `topic` (resolved) in the launch file; empty when none does (a
/// topic fed from outside the file).
std::vector<std::string> publishersOf(const LaunchConfig& cfg, const std::string& topic);

/// A component as a run folder's launch.yaml recorded it, read without validation (its files may
/// be gone, its types unknown to this build): for tools that interpret a finished run.
struct RecordedComponent {
  std::string type;
  std::map<std::string, std::string> scalars;               // parameter -> its text
  std::map<std::string, std::vector<double>> number_lists;  // parameters that are number lists
};
/// Every component of a recorded launch.yaml; throws std::runtime_error naming the file when it
/// cannot be read or has no `components` map.
std::map<std::string, RecordedComponent> readRecordedComponents(const std::string& path);

/// "imu" -> "<vehicle>/imu"; "/x/imu" -> "x/imu"; "{instance}" -> the instance name.
std::string resolveTopic(const std::string& name, const std::string& vehicle,
                         const std::string& instance);
/// A ROS 2 topic name, as ROS 2 maps it onto DDS: "/imu/data" -> "rt/imu/data"; a relative
/// name is in the vehicle's namespace, "odometry/filtered" -> "rt/<vehicle>/odometry/filtered";
/// "{instance}" -> the instance name. Topics of ROS 2 message types are resolved so.
std::string resolveRos2Topic(const std::string& name, const std::string& vehicle,
                             const std::string& instance);
/// A component's default topic as `fusion components` and the READMEs show it, before a
/// vehicle is known: "<vehicle>/imu", "/x" -> "x"; a ROS 2 type's as its DDS name,
/// "rt/imu/data", "rt/<vehicle>/odometry/filtered".
std::string topicPattern(const std::string& type_name, const std::string& default_topic);
/// The QoS of a ROS 2 topic, the one a ROS 2 endpoint left at its defaults matches: a writer
/// as ROS's default profile (reliable, volatile, keep-last 10); a reader best effort, volatile
/// (it matches reliable and best-effort writers: the default and the sensor-data profiles),
/// keep-last 100. No partition (ROS 2 uses none).
QosSettings ros2Qos(Direction direction);
/// Where a ROS 2 participant says which ROS 2 nodes it holds (rmw_dds_common).
inline constexpr const char* kRos2DiscoveryTopic = "ros_discovery_info";
/// True when a component of the file has a topic of a ROS 2 type: its nodes then announce their
/// components as ROS 2 nodes on kRos2DiscoveryTopic.
bool usesRos2(const LaunchConfig& cfg);

}  // namespace fusion::runtime
