// ROS 2 on the wire, the runtime's side: names (ROS 2's topic and type mapping), the QoS a ROS 2
// endpoint at its defaults matches, stamps, and the launch file's bindings of ROS 2 types.
#include <gtest/gtest.h>

#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/wire_types.hpp"

using namespace fusion::runtime;

TEST(Ros2Wire, TopicsMapAsRos2MapsThem) {
  EXPECT_EQ(resolveRos2Topic("/imu/data", "demo", "imu"), "rt/imu/data");
  EXPECT_EQ(resolveRos2Topic("odometry/filtered", "demo", "b"), "rt/demo/odometry/filtered");
  EXPECT_EQ(resolveRos2Topic("{instance}/odom", "car", "bridge"), "rt/car/bridge/odom");
  EXPECT_EQ(resolveRos2Topic("/tf", "demo", "b"), "rt/tf");
}

TEST(Ros2Wire, TypeNamesAreRos2s) {
  EXPECT_STREQ(WireTraits<sensor_msgs::msg::Imu>::name, "sensor_msgs::msg::dds_::Imu_");
  EXPECT_STREQ(WireTraits<nav_msgs::msg::Odometry>::name, "nav_msgs::msg::dds_::Odometry_");
  EXPECT_STREQ(WireTraits<tf2_msgs::msg::TFMessage>::name, "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_STREQ(WireTraits<diagnostic_msgs::msg::DiagnosticArray>::name,
               "diagnostic_msgs::msg::dds_::DiagnosticArray_");
  EXPECT_TRUE(isRos2Type("geometry_msgs::msg::dds_::TwistWithCovarianceStamped_"));
  EXPECT_FALSE(isRos2Type(WireTraits<fusion::msg::Imu>::name));
  for (const auto& n : wireTypeNames())
    EXPECT_TRUE(isWireType(n)) << n;
}

TEST(Ros2Wire, QosMatchesARos2EndpointAtItsDefaults) {
  const QosSettings w = ros2Qos(Direction::kPublish);
  EXPECT_TRUE(w.reliable);  // ROS 2's default profile: reliable, volatile, keep-last 10
  EXPECT_FALSE(w.transient_local);
  EXPECT_EQ(w.history_depth, 10);
  const QosSettings r = ros2Qos(Direction::kSubscribe);
  EXPECT_FALSE(r.reliable);  // best effort: matches the default and the sensor-data profiles
  EXPECT_FALSE(r.transient_local);
}

TEST(Ros2Wire, StampsRoundTripAndSaturate) {
  for (int64_t ns : {int64_t{0}, int64_t{1}, int64_t{999'999'999}, int64_t{1'000'000'000},
                     int64_t{1'798'157'762'222'776'260}, int64_t{-1}, int64_t{-1'700'000'000}}) {
    const auto t = rosTime(ns);
    EXPECT_LT(t.nanosec(), 1'000'000'000u);
    EXPECT_EQ(rosStampNs(t), ns) << ns;
  }
  // -1.7 s is {sec -2, nanosec 3e8} (builtin_interfaces/Time).
  EXPECT_EQ(rosTime(-1'700'000'000).sec(), -2);
  EXPECT_EQ(rosTime(-1'700'000'000).nanosec(), 300'000'000u);
  EXPECT_EQ(rosTime(INT64_MAX).sec(), INT32_MAX);
}

TEST(Ros2Wire, ALaunchFileBindsRos2TypesToRos2NamesAndQos) {
  const LaunchConfig cfg = loadLaunchString(R"(vehicle: car
components:
  b: {type: ros2_bridge, topics: {odom: /odom}}
  out: {type: ros2_sensor_out}
nodes:
  n: {components: [b, out]}
)",
                                            "test.yaml");
  const auto& b = cfg.components.at("b");
  EXPECT_EQ(b.topic("odom")->topic, "rt/odom");
  EXPECT_EQ(b.topic("fix")->topic, "rt/car/fix/filtered");
  EXPECT_EQ(b.topic("tf")->topic, "rt/tf");
  EXPECT_EQ(b.topic("nav")->topic, "car/now/nav");  // the framework's own: unchanged
  EXPECT_EQ(b.topic("odom")->qos, ros2Qos(Direction::kPublish));
  EXPECT_EQ(cfg.components.at("out").topic("ros_imu")->topic, "rt/imu/data");
}
