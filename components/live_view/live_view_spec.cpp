// live_view's description: parameters, the watched topics (by name: part of the topic graph and
// so of a secured vehicle's permissions) and the rule that a secured live_view reads with an
// identity of its own that publishes nothing.
#include "live_view_spec.hpp"

#include <set>

#include "fusion/runtime/qos.hpp"

namespace fusion::components::live_view {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;

std::vector<Watched> watchedTopics(const runtime::LaunchConfig& cfg, const std::string& inst) {
  std::map<std::string, Watched> published;
  for (const auto& [name, cc] : cfg.components) {
    for (const auto& b : cc.topics)
      if (b.direction == Direction::kPublish && !published.count(b.topic))
        published[b.topic] = {b.topic, b.type_name, b.qos, false};
    if (cc.heartbeat_period_s > 0 && name != inst && !cc.heartbeat_topic.empty())
      published[cc.heartbeat_topic] = {cc.heartbeat_topic,
                                       runtime::WireTraits<msg::Heartbeat>::name,
                                       runtime::defaultQos(runtime::QosRole::kHealth), true};
  }
  const std::string want = cfg.components.at(inst).params.getString("topics");
  std::vector<Watched> out;
  if (want == "all") {
    for (const auto& [t, w] : published)
      out.push_back(w);
    return out;
  }
  for (const auto& t : runtime::splitList(want)) {
    const auto it = published.find(runtime::resolveTopic(t, cfg.vehicle, inst));
    if (it != published.end()) out.push_back(it->second);
  }
  return out;
}

namespace {
std::vector<std::string> byName(const runtime::LaunchConfig& cfg, const std::string& inst) {
  std::vector<std::string> out;
  for (const auto& w : watchedTopics(cfg, inst))
    out.push_back(w.topic);
  return out;
}

std::vector<std::pair<std::string, std::string>> check(const runtime::LaunchConfig& cfg,
                                                       const std::string& inst) {
  std::vector<std::pair<std::string, std::string>> out;
  const auto& self = cfg.components.at(inst);
  // Each listed topic must be one the file publishes.
  const std::string want = self.params.getString("topics");
  if (want != "all") {
    std::set<std::string> known;
    for (const auto& w : watchedTopics(cfg, inst))
      known.insert(w.topic);
    for (const auto& t : runtime::splitList(want))
      if (!known.count(runtime::resolveTopic(t, cfg.vehicle, inst)))
        out.push_back({"parameters.topics",
                       "'" + t +
                           "' is not published by a component of this launch file, nor a "
                           "heartbeat (use all, or names as `fusion check` lists them)"});
  }
  // A secured vehicle: the view's node must publish nothing but heartbeats, so that its
  // identity (the node's) is read-only and nothing reached through the dashboard could write
  // into the vehicle.
  if (cfg.security.enabled)
    for (const auto& n : cfg.nodes) {
      if (std::find(n.components.begin(), n.components.end(), inst) == n.components.end()) continue;
      for (const auto& c : n.components) {
        const auto it = cfg.components.find(c);
        if (it == cfg.components.end()) continue;
        for (const auto& b : it->second.topics)
          if (b.direction == Direction::kPublish) {
            out.push_back({"type",
                           "in a launch file with security:, a live_view reads with a read-only "
                           "identity, but its node '" +
                               n.name + "' also holds '" + c + "', which publishes " + b.topic +
                               ": put the live_view in a node of its own"});
            return out;
          }
      }
    }
  return out;
}
}  // namespace

ComponentSpec describe() {
  ComponentSpec s;
  s.summary =
      "the vehicle live in a browser or in Foxglove: a Foxglove WebSocket server for its "
      "topics and a built-in dashboard on the same port";
  s.subscribes_by_name = byName;
  s.check = check;
  s.params = {
      ParamSpec::Int("port", 8765)
          .range(0, 65535)
          .doc("TCP port of both the WebSocket (ws://HOST:PORT) and the dashboard "
               "(http://HOST:PORT/); 0 = any free port (the log line says which)"),
      ParamSpec::String("bind", "127.0.0.1")
          .doc("address to listen on: 127.0.0.1 (this host only) unless the vehicle's network "
               "must see it (0.0.0.0: every interface; then set a token)"),
      ParamSpec::String("token", "")
          .doc("when set, the page and the socket need ?token=<token> in their URL (401 "
               "otherwise); \"\" = none"),
      ParamSpec::String("topics", "all")
          .doc("comma-separated topics (relative to the vehicle, or /absolute) to serve, or "
               "all: every topic a component of the file publishes and every heartbeat"),
      ParamSpec::Bool("ros2_view", true)
          .doc("also serve the sensors and estimates as ROS 2 standard messages under "
               "/ros/<topic> (Imu, MagneticField, NavSatFix, TwistWithCovarianceStamped), as "
               "the recorder's MCAP does, so Foxglove's panels show them natively"),
      ParamSpec::Double("dashboard_rate_hz", 10)
          .range(0.1, 100)
          .withUnit("Hz")
          .doc("how often the dashboard's state (/live/dashboard) and the server time go out"),
      ParamSpec::Double("tracks_period_s", 1)
          .range(0.1, 60)
          .withUnit("s")
          .doc("how often the paths (/live/tracks) and each client's own figures "
               "(/live/client) go out"),
      ParamSpec::Int("history_points", 2000)
          .range(16, 100000)
          .doc("points kept per path: when full, every second one goes (the path of a whole "
               "run stays drawn, at a coarser spacing)"),
      ParamSpec::Int("max_clients", 16)
          .range(1, 1000)
          .doc("WebSocket clients at once; one more is refused (HTTP 503)"),
      ParamSpec::Int("client_queue_messages", 2000)
          .range(16, 1000000)
          .doc("messages queued per client: a client that reads slower loses the oldest "
               "(counted per client, shown on its page)"),
      ParamSpec::Int("client_queue_kib", 8192)
          .range(64, 1048576)
          .withUnit("KiB")
          .doc("bytes queued per client, the same way"),
      ParamSpec::Int("max_client_message_kib", 1024)
          .range(1, 65536)
          .withUnit("KiB")
          .doc("largest message a client may send (a larger one closes it: 1009 message too "
               "big)"),
  };
  return s;
}

}  // namespace fusion::components::live_view
