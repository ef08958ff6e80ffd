// ros2_bridge: the vehicle's estimates for ROS 2 consumers. From the fused state (nav_now's, at
// the IMU rate, or any filter's NavState) and the IMU's body rate it publishes, each at its own
// rate of data time:
//   nav_msgs/Odometry     pose of base_link (FLU) in a local ENU frame (REP-105 map or odom,
//                         its origin a parameter), twist in base_link, 6x6 covariances from the
//                         15-state error covariance (core/nav/ros_frames.hpp);
//   sensor_msgs/NavSatFix the fused position, its covariance ENU (type KNOWN);
//   tf2_msgs/TFMessage    the same pose as the transform map -> base_link;
//   diagnostic_msgs/DiagnosticArray  one status per component of the vehicle, from its
//                         heartbeat: level OK / WARN / ERROR from its health, its counters as
//                         key-values (a silent component: STALE).
// Topics are ROS 2 names (DDS rt/...), QoS ROS 2's default profile.
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include "../common/nav_state.hpp"
#include "../common/ros2_convert.hpp"
#include "../common/wire_eigen.hpp"
#include "fusion/estimation/status.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;
using runtime::WireTraits;

// The components whose heartbeats feed the diagnostics: `diagnostics_of`, or every other
// component of the file with a heartbeat.
std::vector<std::string> diagnosed(const runtime::LaunchConfig& cfg, const std::string& self) {
  const std::string& list = cfg.components.at(self).params.getString("diagnostics_of");
  std::vector<std::string> out;
  if (!list.empty()) {
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');)
      if (!item.empty()) out.push_back(item);
    return out;
  }
  for (const auto& [inst, cc] : cfg.components)
    if (inst != self && cc.heartbeat_period_s > 0) out.push_back(inst);
  return out;
}

class Ros2Bridge : public runtime::Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "the fused state as ROS 2 Odometry, NavSatFix and /tf; health as /diagnostics";
    s.params = {
        ParamSpec::DoubleList("origin_lla", {})
            .doc("origin of the local ENU frame: latitude (deg), longitude (deg), ellipsoidal "
                 "height (m); empty: the first estimate's position (logged)"),
        ParamSpec::String("map_frame", "map")
            .doc("frame_id of the pose and the transform's parent (REP-105: map, or odom)"),
        ParamSpec::String("base_frame", "base_link")
            .doc("child_frame_id: the body frame, FLU (REP-103)"),
        ParamSpec::Double("odom_rate_hz", 0)
            .range(0, 10000)
            .withUnit("Hz")
            .doc("Odometry rate in data time; 0: every estimate (nav_now: the IMU's rate)"),
        ParamSpec::Double("tf_rate_hz", 0)
            .range(0, 10000)
            .withUnit("Hz")
            .doc("/tf rate in data time; 0: every estimate"),
        ParamSpec::Double("fix_rate_hz", 10)
            .range(0, 10000)
            .withUnit("Hz")
            .doc("NavSatFix rate in data time; 0: every estimate"),
        ParamSpec::Double("diagnostics_rate_hz", 1)
            .range(0.01, 100)
            .withUnit("Hz")
            .doc("DiagnosticArray rate (wall time of the runtime clock)"),
        ParamSpec::String("diagnostics_of", "")
            .doc("comma-separated instances whose heartbeats become diagnostics; empty: every "
                 "other component of the launch file"),
        ParamSpec::Double("stale_after_s", 5)
            .range(0.1, 3600)
            .withUnit("s")
            .doc("a component whose heartbeat is older than this is reported STALE"),
    };
    s.topics = {
        {"nav", Direction::kSubscribe, WireTraits<msg::NavState>::name, "now/nav", QosRole::kSensor,
         "the fused state (nav_now's, or a filter's)"},
        {"imu", Direction::kSubscribe, WireTraits<msg::Imu>::name, "imu", QosRole::kSensor,
         "the body rate for the twist (angular part, minus the estimated gyro bias)"},
        {"odom", Direction::kPublish, WireTraits<nav_msgs::msg::Odometry>::name,
         "odometry/filtered", QosRole::kEstimate, "nav_msgs/Odometry (ROS 2)"},
        {"fix", Direction::kPublish, WireTraits<sensor_msgs::msg::NavSatFix>::name, "fix/filtered",
         QosRole::kEstimate, "sensor_msgs/NavSatFix of the fused position"},
        {"tf", Direction::kPublish, WireTraits<tf2_msgs::msg::TFMessage>::name, "/tf",
         QosRole::kEstimate, "map -> base_link"},
        {"diagnostics", Direction::kPublish,
         WireTraits<diagnostic_msgs::msg::DiagnosticArray>::name, "/diagnostics", QosRole::kHealth,
         "diagnostic_msgs/DiagnosticArray"},
    };
    s.subscribes_by_name = [](const runtime::LaunchConfig& cfg, const std::string& self) {
      std::vector<std::string> topics;
      for (const auto& inst : diagnosed(cfg, self)) {
        auto it = cfg.components.find(inst);
        if (it != cfg.components.end() && it->second.heartbeat_period_s > 0)
          topics.push_back(it->second.heartbeat_topic);
      }
      return topics;
    };
    s.check = [](const runtime::LaunchConfig& cfg, const std::string& self) {
      std::vector<std::pair<std::string, std::string>> problems;
      const auto& p = cfg.components.at(self).params;
      const auto& o = p.getDoubleList("origin_lla");
      if (!o.empty() && (o.size() != 3 || std::abs(o[0]) > 90 || std::abs(o[1]) > 180))
        problems.push_back({"parameters.origin_lla",
                            "empty, or latitude (|.| <= 90), longitude (|.| <= 180), height"});
      for (const auto& inst : diagnosed(cfg, self)) {
        auto it = cfg.components.find(inst);
        if (it == cfg.components.end())
          problems.push_back({"parameters.diagnostics_of", "no component '" + inst + "'"});
        else if (it->second.heartbeat_period_s <= 0)
          problems.push_back({"parameters.diagnostics_of",
                              "'" + inst + "' has no heartbeat (heartbeat_period_s: 0)"});
      }
      return problems;
    };
    return s;
  }

  void configure() override {
    const auto& p = params();
    map_frame_ = p.getString("map_frame");
    base_frame_ = p.getString("base_frame");
    auto period = [&](const char* k) {
      const double r = p.getDouble(k);
      return r > 0 ? std::llround(1e9 / r) : int64_t{0};
    };
    odom_period_ns_ = period("odom_rate_hz");
    tf_period_ns_ = period("tf_rate_hz");
    fix_period_ns_ = period("fix_rate_hz");
    stale_ns_ = std::llround(p.getDouble("stale_after_s") * 1e9);
    const auto& o = p.getDoubleList("origin_lla");
    if (o.size() == 3) plane_.emplace(nav::wgs84::fromDegrees(o[0], o[1], o[2]));
    odom_ = advertise<nav_msgs::msg::Odometry>("odom");
    fix_ = advertise<sensor_msgs::msg::NavSatFix>("fix");
    tf_ = advertise<tf2_msgs::msg::TFMessage>("tf");
    diagnostics_ = advertise<diagnostic_msgs::msg::DiagnosticArray>("diagnostics");
    subscribe<msg::Imu>("imu", [this](const msg::Imu& m) {
      w_b_ = vec(m.angular_rate_radps());
      var_w_ = mat(m.angular_rate_covariance());
      have_imu_ = true;
    });
    subscribe<msg::NavState>("nav", [this](const msg::NavState& m) { onNav(m); });
    for (const auto& inst : diagnosed(launchConfig(), name())) {
      const auto& cc = launchConfig().components.at(inst);
      subscribeTopic<msg::Heartbeat>(cc.heartbeat_topic, runtime::defaultQos(QosRole::kHealth),
                                     [this, inst](const msg::Heartbeat& hb) {
                                       Seen& s = seen_[inst];
                                       s.hb = hb;
                                       s.at_ns = clock().now_ns();
                                       s.heard = true;
                                     });
      seen_[inst];
    }
    every(1.0 / p.getDouble("diagnostics_rate_hz"), [this] { publishDiagnostics(); });
  }

 private:
  struct Seen {
    msg::Heartbeat hb;
    int64_t at_ns = 0;
    bool heard = false;
  };

  static bool due(int64_t t, int64_t period, int64_t* last) {
    if (period > 0 && *last != INT64_MIN && t - *last < period) return false;
    *last = t;
    return true;
  }

  void onNav(const msg::NavState& m) {
    NavEstimate e;
    if (!readNavState(m, &e)) {
      ++counter(m.status() != 0 ? "no_estimate" : "rejected_malformed");
      return;
    }
    if (!plane_) {
      plane_.emplace(e.s.pos);
      log().info("local ", map_frame_, " frame: ENU at the first estimate, lat ",
                 e.s.pos.lat_rad * 180 / M_PI, " deg, lon ", e.s.pos.lon_rad * 180 / M_PI,
                 " deg, h ", e.s.pos.h_m, " m (set origin_lla to fix it)");
    }
    newest_ns_ = e.t_ns;
    // The angular rate: the newest IMU sample minus the estimated gyro bias, its variance the
    // sample's plus the bias estimate's. Before an IMU sample: zero, variance -1 (not provided).
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    Eigen::Matrix3d var_w = -Eigen::Matrix3d::Identity();
    if (have_imu_) {
      w = w_b_ - e.bg;
      var_w = var_w_ + e.P.block<3, 3>(nav::error_state::kGyroBias, nav::error_state::kGyroBias);
    }
    const nav::ros::Odometry o = nav::ros::toOdometry(*plane_, e.s, e.P, w, var_w);
    if (due(e.t_ns, odom_period_ns_, &last_odom_)) {
      ros2::toRos(o, e.t_ns, map_frame_, base_frame_, &odom_msg_);
      if (odom_.publish(odom_msg_)) ++counter("odometry_published");
    }
    if (due(e.t_ns, tf_period_ns_, &last_tf_)) {
      tf2_msgs::msg::TFMessage tf;
      tf.transforms().resize(1);
      ros2::toRos(o, e.t_ns, map_frame_, base_frame_, &tf.transforms()[0]);
      if (tf_.publish(tf)) ++counter("tf_published");
    }
    if (due(e.t_ns, fix_period_ns_, &last_fix_)) {
      ros2::navSatFix(e.t_ns, e.s.pos, e.P.block<3, 3>(0, 0), base_frame_, &fix_msg_);
      if (fix_.publish(fix_msg_)) ++counter("fix_published");
    }
  }

  void publishDiagnostics() {
    if (seen_.empty()) return;
    diagnostic_msgs::msg::DiagnosticArray a;
    a.header().stamp(runtime::rosTime(newest_ns_ == INT64_MIN ? 0 : newest_ns_));
    const int64_t now = clock().now_ns();
    for (const auto& [inst, s] : seen_) {
      diagnostic_msgs::msg::DiagnosticStatus st;
      st.name(launchConfig().vehicle + "/" + inst);
      st.hardware_id(launchConfig().vehicle);
      if (!s.heard || now - s.at_ns > stale_ns_) {
        st.level(3);  // STALE
        st.message(s.heard ? "no heartbeat for " + std::to_string((now - s.at_ns) / 1'000'000'000) +
                                 " s"
                           : "no heartbeat heard");
      } else {
        // Heartbeat status: 0 ok, 1 degraded, 2 failed -> OK, WARN, ERROR.
        st.level(static_cast<uint8_t>(std::min<int>(s.hb.status(), 2)));
        st.message(s.hb.message().empty() ? std::string(st.level() == 0 ? "ok" : "degraded")
                                          : s.hb.message());
        diagnostic_msgs::msg::KeyValue type;
        type.key("type");
        type.value(s.hb.component_type());
        st.values().push_back(type);
        for (std::size_t i = 0; i < s.hb.counter_names().size() && i < s.hb.counter_values().size();
             ++i) {
          diagnostic_msgs::msg::KeyValue kv;
          kv.key(s.hb.counter_names()[i]);
          kv.value(std::to_string(s.hb.counter_values()[i]));
          st.values().push_back(kv);
        }
      }
      a.status().push_back(st);
    }
    if (diagnostics_.publish(a)) ++counter("diagnostics_published");
  }

  std::string map_frame_, base_frame_;
  int64_t odom_period_ns_ = 0, tf_period_ns_ = 0, fix_period_ns_ = 0, stale_ns_ = 0;
  int64_t last_odom_ = INT64_MIN, last_tf_ = INT64_MIN, last_fix_ = INT64_MIN;
  int64_t newest_ns_ = INT64_MIN;
  std::optional<nav::ros::LocalEnu> plane_;
  runtime::Publisher<nav_msgs::msg::Odometry> odom_;
  runtime::Publisher<sensor_msgs::msg::NavSatFix> fix_;
  runtime::Publisher<tf2_msgs::msg::TFMessage> tf_;
  runtime::Publisher<diagnostic_msgs::msg::DiagnosticArray> diagnostics_;
  nav_msgs::msg::Odometry odom_msg_;
  sensor_msgs::msg::NavSatFix fix_msg_;
  Eigen::Vector3d w_b_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d var_w_ = Eigen::Matrix3d::Zero();
  bool have_imu_ = false;
  std::map<std::string, Seen> seen_;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Ros2Bridge;
FUSION_REGISTER_COMPONENT("ros2_bridge", Ros2Bridge)
