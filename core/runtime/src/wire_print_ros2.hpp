#pragma once
// Internal: the one-line text of each ROS 2 message type (`fusion echo`), with ROS's field names
// and conventions (ENU, FLU, quaternions x y z w).
#include <string>

#include "ros2_msgs.h"

namespace fusion::runtime {

std::string print(const sensor_msgs::msg::Imu& m);
std::string print(const sensor_msgs::msg::MagneticField& m);
std::string print(const sensor_msgs::msg::NavSatFix& m);
std::string print(const geometry_msgs::msg::TwistWithCovarianceStamped& m);
std::string print(const geometry_msgs::msg::PoseWithCovarianceStamped& m);
std::string print(const geometry_msgs::msg::PoseStamped& m);
std::string print(const geometry_msgs::msg::TwistStamped& m);
std::string print(const geometry_msgs::msg::Vector3Stamped& m);
std::string print(const geometry_msgs::msg::PointStamped& m);
std::string print(const geometry_msgs::msg::QuaternionStamped& m);
std::string print(const geometry_msgs::msg::TransformStamped& m);
std::string print(const nav_msgs::msg::Odometry& m);
std::string print(const tf2_msgs::msg::TFMessage& m);
std::string print(const diagnostic_msgs::msg::DiagnosticArray& m);
std::string print(const rmw_dds_common::msg::ParticipantEntitiesInfo& m);

}  // namespace fusion::runtime
