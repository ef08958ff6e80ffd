// live_view: the vehicle live over the Foxglove WebSocket protocol (core/live server.hpp), and the
// built-in dashboard (web/, served from the same port) fed by its own JSON channels. Thin: the
// protocol, the queues and the dashboard's model are core/live's; this adapts topics to them.
//
// Channels: every watched topic in its own wire type (CDR; the project's types with their IDL
// as ros2idl, the ROS 2 ones as ros2msg, as the recorder's MCAP), named as ROS 2 names them
// (/demo/imu; rt/x -> /x); with ros2_view the standard-message view under /ros/<topic>
// (ros2_view.hpp); and three JSON channels: /live/dashboard (the dashboard's state, at
// dashboard_rate_hz), /live/tracks (every path, decimated) and /live/client (the receiving
// client's own sent/dropped/queued figures). Message times are sample times, and the server
// time (the `time` capability) is the data time: Foxglove's timeline follows the vehicle.
//
// The vehicle never waits for a client: a callback serializes a sample only when some client
// subscribed to its channel, and hands it to the server's bounded per-client queues.
#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include "../common/nav_state.hpp"
#include "../common/ros2_convert.hpp"
#include "../common/ros2_view.hpp"
#include "fusion/estimation/consistency.hpp"
#include "fusion/live/dashboard.hpp"
#include "fusion/live/server.hpp"
#include "fusion/nav/ros_frames.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/log.hpp"
#include "fusion/runtime/wire_schema.hpp"
#include "fusion/scenario/scenario.hpp"
#include "fusion/sim/trajectory.hpp"
#include "live_view_spec.hpp"
#include "web_assets.hpp"

namespace fusion::components {
namespace {

using runtime::WireTraits;

class LiveView : public runtime::Component {
 public:
  static runtime::ComponentSpec describe() { return live_view::describe(); }

  void configure() override {
    const auto& p = params();
    live::DashboardConfig dc;
    dc.history_points = static_cast<std::size_t>(p.getInt("history_points"));
    dashboard_ = live::Dashboard(dc);
    const auto watched = live_view::watchedTopics(launchConfig(), name());
    std::vector<live::Channel> channels;
    auto add = [&](const std::string& topic, const std::string& type) -> uint32_t {
      runtime::WireSchema s;
      if (!runtime::wireSchema(type, &s)) return 0;
      const uint32_t id = static_cast<uint32_t>(channels.size() + 1);
      channels.push_back({id, topic, "cdr", s.name, s.text, s.encoding});
      return id;
    };
    for (const auto& w : watched) {
      const std::string ros_name =
          "/" + (w.topic.rfind("rt/", 0) == 0 ? w.topic.substr(3) : w.topic);
      Stream st;
      st.type = w.type;
      st.channel = add(ros_name, w.type);
      if (st.channel == 0) {
        log().warn("not serving ", w.topic, ": no schema for ", w.type);
        continue;
      }
      if (p.getBool("ros2_view")) {
        for (const auto& v : ros2Views(w.type))
          st.views.push_back(add("/ros" + ros_name + v.suffix, v.type_name));
        // An estimate also as Odometry in the local map frame (REP-105, ENU at the dashboard's
        // origin; base_link FLU), which Foxglove's 3D panel draws with its covariance.
        if (w.type == WireTraits<msg::NavState>::name)
          st.odometry =
              add("/ros" + ros_name + "/odometry", WireTraits<nav_msgs::msg::Odometry>::name);
      }
      streams_.push_back(std::move(st));
      subscribeStream(w, streams_.size() - 1);
    }
    const uint32_t first_json = static_cast<uint32_t>(channels.size() + 1);
    channels.push_back({first_json, "/live/dashboard", "json", "fusion.live.Dashboard",
                        live::Dashboard::stateSchema(), "jsonschema"});
    channels.push_back({first_json + 1, "/live/tracks", "json", "fusion.live.Tracks",
                        live::Dashboard::tracksSchema(), "jsonschema"});
    channels.push_back(
        {first_json + 2, "/live/client", "json", "fusion.live.Client",
         R"({"type":"object","properties":{"id":{"type":"integer"},)"
         R"("sent":{"type":"integer"},"dropped":{"type":"integer"},)"
         R"("queued_messages":{"type":"integer"},"queued_bytes":{"type":"integer"}}})",
         "jsonschema"});
    dashboard_channel_ = first_json;
    tracks_channel_ = first_json + 1;
    client_channel_ = first_json + 2;
    channel_count_ = channels.size();

    live::ServerOptions o;
    o.name = "fusion live_view " + vehicle() + "/" + name();
    o.bind = p.getString("bind");
    o.port = static_cast<uint16_t>(p.getInt("port"));
    o.token = p.getString("token");
    o.max_clients = static_cast<std::size_t>(p.getInt("max_clients"));
    o.queue.max_frames = static_cast<std::size_t>(p.getInt("client_queue_messages"));
    o.queue.max_bytes = static_cast<std::size_t>(p.getInt("client_queue_kib")) * 1024;
    o.max_request_bytes = static_cast<std::size_t>(p.getInt("max_client_message_kib")) * 1024;
    o.metadata = {{"vehicle", vehicle()}, {"launch_file", launchConfig().file}};
    server_ = std::make_unique<live::Server>(o, std::move(channels), live_view::webAssets(),
                                             [this](const std::string& w) { log().warn(w); });
    loadTruth();
    every(1.0 / p.getDouble("dashboard_rate_hz"), [this] { tick(); });
    every(p.getDouble("tracks_period_s"), [this] { slowTick(); });
  }

  void start() override {
    try {
      server_->start();
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string(e.what()) +
                               " (parameters port and bind; port: 0 takes any free one)");
    }
    const auto& p = params();
    std::string host = p.getString("bind");
    if (host == "0.0.0.0" || host == "::") host = "127.0.0.1";
    const std::string token = p.getString("token");
    const std::string q = token.empty() ? "" : "?token=<token>";
    const std::string at = host + ":" + std::to_string(server_->port());
    log().info("live view: dashboard http://", at, "/", q, " , Foxglove ws://", at, q, " (",
               channel_count_, " channels)");
    // Every warning of this process as it is logged (the other processes' reach the view as
    // their components' heartbeat problems); handed to the strand by tick().
    observer_ = runtime::addLogObserver(
        [this](runtime::LogLevel, const std::string& tag, const std::string& text) {
          std::lock_guard<std::mutex> lock(logged_mutex_);
          if (logged_.size() < 1000) logged_.push_back({tag.substr(tag.rfind('/') + 1), text});
        });
    if (p.getString("bind") != "127.0.0.1" && token.empty())
      log().warn("live view listens on ", p.getString("bind"),
                 " without a token: anyone who reaches this host can watch the vehicle");
  }

  void stop() override {
    if (observer_) runtime::removeLogObserver(observer_);
    observer_ = 0;
    if (!server_) return;
    report();
    server_->stop();
  }

 private:
  struct Stream {
    std::string type;
    uint32_t channel = 0;
    std::vector<uint32_t> views;  // the ROS 2 view's channels (0: none)
    uint32_t odometry = 0;        // an estimate's Odometry in the map frame (0: none)
  };

  void subscribeStream(const live_view::Watched& w, std::size_t k) {
    subscribeTopicOfType(w.topic, w.type, w.qos, [this, k](const void* m) { onSample(k, m); });
  }

  template <class T>
  static int64_t stampOf(const void* m) {
    return static_cast<const T*>(m)->header().stamp_ns();
  }

  void onSample(std::size_t k, const void* m) {
    const Stream& s = streams_[k];
    int64_t t = INT64_MIN;
    if (s.type == WireTraits<msg::Imu>::name) {
      t = stampOf<msg::Imu>(m);
      dashboard_.sensorTime(t);
    } else if (s.type == WireTraits<msg::MagneticField>::name) {
      t = stampOf<msg::MagneticField>(m);
      dashboard_.sensorTime(t);
    } else if (s.type == WireTraits<msg::GnssFix>::name) {
      t = stampOf<msg::GnssFix>(m);
      dashboard_.sensorTime(t);
    } else if (s.type == WireTraits<msg::GnssRaw>::name) {
      t = stampOf<msg::GnssRaw>(m);
      dashboard_.sensorTime(t);
    } else if (s.type == WireTraits<msg::NavState>::name) {
      t = stampOf<msg::NavState>(m);
      onNav(*static_cast<const msg::NavState*>(m));
      if (s.odometry && server_->wanted(s.odometry))
        odometry(s.odometry, *static_cast<const msg::NavState*>(m));
    } else if (s.type == WireTraits<msg::FilterHealth>::name) {
      t = stampOf<msg::FilterHealth>(m);
      onHealth(*static_cast<const msg::FilterHealth*>(m));
    } else if (s.type == WireTraits<msg::Heartbeat>::name) {
      onHeartbeat(*static_cast<const msg::Heartbeat*>(m));
    }
    const uint64_t stamp =
        static_cast<uint64_t>(std::max<int64_t>(t == INT64_MIN ? dashboard_.dataTimeNs() : t, 0));
    if (server_->wanted(s.channel))
      server_->publish(s.channel, stamp,
                       std::make_shared<const std::string>(runtime::serializeSample(s.type, m)));
    bool view_wanted = false;
    for (const uint32_t v : s.views)
      view_wanted = view_wanted || server_->wanted(v);
    if (!view_wanted) return;
    auto bytes = ros2ViewBytes(s.type, m);
    for (std::size_t i = 0; i < bytes.size() && i < s.views.size(); ++i)
      if (!bytes[i].empty())
        server_->publish(s.views[i], stamp,
                         std::make_shared<const std::string>(std::move(bytes[i])));
  }

  void onNav(const msg::NavState& m) {
    const std::string& who = m.header().source();
    if (m.status() != 0) {
      dashboard_.noEstimate(who, m.header().stamp_ns());
      return;
    }
    live::EstimateInput e;
    e.estimator = who;
    e.t_ns = m.header().stamp_ns();
    e.lat_deg = m.lat_deg();
    e.lon_deg = m.lon_deg();
    e.alt_m = m.alt_m();
    const std::size_t n = m.state_dim();
    if (n >= 3 && m.covariance().size() >= n * n)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          e.P_ned[i][j] = m.covariance()[static_cast<std::size_t>(i) * n + j];
    const auto& v = m.velocity_ned_mps();
    e.speed_mps = std::hypot(v.x(), v.y());
    const auto& q = m.q_nb();
    e.yaw_rad =
        std::atan2(2 * (q.w() * q.z() + q.x() * q.y()), 1 - 2 * (q.y() * q.y() + q.z() * q.z()));
    e.resets = m.reset_counter();
    e.recentred = m.recentred_counter();
    dashboard_.estimate(e);
  }

  void odometry(uint32_t channel, const msg::NavState& m) {
    NavEstimate e;
    nav::wgs84::Geodetic origin;
    if (!readNavState(m, &e) || !dashboard_.origin(&origin)) return;
    if (!plane_ || plane_->origin().lat_rad != origin.lat_rad ||
        plane_->origin().lon_rad != origin.lon_rad || plane_->origin().h_m != origin.h_m)
      plane_.emplace(origin);
    // No angular rate here (the IMU is not joined to the estimate): zero, marked not provided.
    const nav::ros::Odometry o = nav::ros::toOdometry(*plane_, e.s, e.P, Eigen::Vector3d::Zero(),
                                                      -Eigen::Matrix3d::Identity());
    nav_msgs::msg::Odometry out;
    ros2::toRos(o, e.t_ns, "map", "base_link", &out);
    server_->publish(channel, static_cast<uint64_t>(std::max<int64_t>(e.t_ns, 0)),
                     std::make_shared<const std::string>(runtime::serializeSample(
                         WireTraits<nav_msgs::msg::Odometry>::name, &out)));
  }

  void onHealth(const msg::FilterHealth& m) {
    live::HealthInput h;
    h.instance = m.instance();
    h.t_ns = m.header().stamp_ns();
    h.status = m.status();
    h.nis = m.nis();
    h.dof = m.nis_dof();
    h.accepted = m.last_accepted();
    h.accepted_total = m.accepted();
    h.rejected_total = m.rejected();
    h.detail = m.detail();
    const auto it = launchConfig().components.find(h.instance);
    if (it != launchConfig().components.end()) {
      h.from_master = it->second.type == "integration_filter";
      const auto g = it->second.params.all().find("gate_probability");
      if (g != it->second.params.all().end() && h.dof > 0) {
        const double pr = it->second.params.getDouble("gate_probability");
        if (pr < 1) h.gate = estimation::chiSquareQuantile(pr, h.dof);
      }
    }
    dashboard_.health(h);
  }

  void onHeartbeat(const msg::Heartbeat& m) {
    live::HeartbeatInput h;
    h.instance = m.instance();
    h.type = m.component_type();
    h.status = m.status();
    h.message = m.message();
    for (std::size_t i = 0; i < m.counter_names().size() && i < m.counter_values().size(); ++i)
      h.counters.push_back({m.counter_names()[i], m.counter_values()[i]});
    dashboard_.heartbeat(h);
  }

  // A simulated vehicle's truth (its first scenario's trajectory), every 0.5 s.
  void loadTruth() {
    for (const auto& [inst, cc] : launchConfig().components) {
      const auto it = cc.params.all().find("scenario");
      if (it == cc.params.all().end()) continue;
      const auto* path = std::get_if<std::string>(&it->second);
      if (!path || path->empty()) continue;
      try {
        const scenario::Scenario sc = scenario::loadScenarioFile(*path);
        sim::Trajectory traj(sc.trajectory);
        for (int64_t t = 0; t <= traj.durationNs(); t += 500'000'000)
          dashboard_.truth(t, traj.at(t).pos);
      } catch (const std::exception& e) {
        log().warn("no truth on the dashboard: ", e.what());
      }
      return;
    }
  }

  std::string serverJson() const {
    const live::ServerStats st = server_->stats();
    nlohmann::json j = {{"clients", st.clients},
                        {"connections", st.connections},
                        {"dropped", st.dropped},
                        {"frames_sent", st.frames_sent},
                        {"queued_bytes", st.queued_bytes},
                        {"peak_client_queue_bytes", st.peak_client_queue_bytes},
                        {"refused", st.refused}};
    return j.dump();
  }

  void tick() {
    const int64_t t = dashboard_.dataTimeNs();
    const uint64_t stamp = static_cast<uint64_t>(std::max<int64_t>(t, 0));
    if (t != INT64_MIN && t != last_time_ns_) {
      server_->time(stamp);
      last_time_ns_ = t;
    }
    {
      std::vector<std::pair<std::string, std::string>> logged;
      {
        std::lock_guard<std::mutex> lock(logged_mutex_);
        logged.swap(logged_);
      }
      for (const auto& [source, text] : logged)
        dashboard_.warning(t, source, text);
    }
    // Warnings as they come, as status messages too (Foxglove shows them in its problems list).
    for (const auto& w : dashboard_.warningsAfter(warned_seq_)) {
      server_->status(live::StatusLevel::kWarning, w.source + ": " + w.text);
      warned_seq_ = w.seq;
    }
    if (dashboard_.changes() == last_changes_ && !server_changed()) return;
    last_changes_ = dashboard_.changes();
    if (server_->wanted(dashboard_channel_))
      server_->publish(dashboard_channel_, stamp,
                       std::make_shared<const std::string>(dashboard_.stateJson(serverJson())));
  }
  bool server_changed() {
    const auto st = server_->stats();
    const bool changed = st.clients != last_clients_ || st.dropped != last_dropped_;
    last_clients_ = st.clients;
    last_dropped_ = st.dropped;
    return changed;
  }

  void slowTick() {
    const uint64_t stamp = static_cast<uint64_t>(std::max<int64_t>(dashboard_.dataTimeNs(), 0));
    if (server_->wanted(tracks_channel_))
      server_->publish(tracks_channel_, stamp,
                       std::make_shared<const std::string>(dashboard_.tracksJson()));
    server_->publishEach(client_channel_, stamp, [](const live::ClientFigures& f) {
      return nlohmann::json({{"id", f.id},
                             {"sent", f.sent},
                             {"dropped", f.dropped},
                             {"queued_messages", f.queued_frames},
                             {"queued_bytes", f.queued_bytes}})
          .dump();
    });
    report();
  }

  // The server's figures as this component's counters (heartbeat, end-of-run summary).
  void report() {
    const live::ServerStats st = server_->stats();
    counter("clients") = static_cast<int64_t>(st.clients);
    counter("client_connections") = static_cast<int64_t>(st.connections);
    counter("client_frames_sent") = static_cast<int64_t>(st.frames_sent);
    counter("client_frames_dropped") = static_cast<int64_t>(st.dropped);
    counter("client_peak_queue_bytes") = static_cast<int64_t>(st.peak_client_queue_bytes);
    counter("pages_served") = static_cast<int64_t>(st.http_requests);
    for (const auto& [reason, n] : st.refused)
      counter("client_refused_" + reason) = static_cast<int64_t>(n);
  }

  live::Dashboard dashboard_;
  std::optional<nav::ros::LocalEnu> plane_;
  int observer_ = 0;
  std::mutex logged_mutex_;
  std::vector<std::pair<std::string, std::string>> logged_;  // (component, text)
  std::unique_ptr<live::Server> server_;
  std::vector<Stream> streams_;
  uint32_t dashboard_channel_ = 0, tracks_channel_ = 0, client_channel_ = 0;
  std::size_t channel_count_ = 0;
  int64_t last_time_ns_ = INT64_MIN;
  uint64_t last_changes_ = 0, warned_seq_ = 0, last_dropped_ = 0;
  std::size_t last_clients_ = 0;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::LiveView;
FUSION_REGISTER_COMPONENT("live_view", LiveView)
