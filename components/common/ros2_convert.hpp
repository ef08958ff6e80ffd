#pragma once
// The ROS 2 standard messages <-> the framework's, for the components that speak ROS 2 (the
// drivers' `source: ros2`, ros2_bridge): stamps, frames (FLU/FRD, ENU/NED through
// core/nav/ros_frames.hpp) and covariance layouts with their "not provided" markers.
#include <array>
#include <string>

#include "fusion/nav/ros_frames.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::components::ros2 {

using nav::Mat3;
using nav::Vec3;

/// "" when a ROS header can be taken: a stamp that is not zero (a driver that does not stamp)
/// and whose nanosec is below 1e9, and the expected frame_id ("" accepts any). Otherwise the
/// reason (zero_stamp, malformed_stamp, frame_id) and *why.
std::string checkHeader(const std_msgs::msg::Header& h, const std::string& expected_frame,
                        std::string* why);

/// What a ROS covariance says: provided (a matrix), not provided (element 0 is -1: Imu's marker),
/// unknown (all zeros), or malformed (a non-finite element, a negative variance).
enum class CovarianceKind { kProvided, kNotProvided, kUnknown, kMalformed };
CovarianceKind covarianceKind(const std::array<double, 9>& c);
/// A provided ROS 3x3 covariance (row-major) in the framework's axes: R c R^T with R = FRD<-FLU
/// or NED<-ENU (the same matrices as back).
Mat3 covarianceFromRos(const std::array<double, 9>& c, const Mat3& R);
std::array<double, 9> covarianceToRos(const Mat3& P, const Mat3& R);
bool finite(const geometry_msgs::msg::Vector3& v);

// The framework's samples as ROS 2 messages (what a ROS 2 driver would publish).
void toRos(const msg::Imu& in, const std::string& frame_id, sensor_msgs::msg::Imu* out);
void toRos(const msg::MagneticField& in, const std::string& frame_id,
           sensor_msgs::msg::MagneticField* out);
/// The fix; its velocity (when it has one) as /fix_velocity does: ENU, in `frame_id`.
void toRos(const msg::GnssFix& in, const std::string& frame_id, sensor_msgs::msg::NavSatFix* out);
bool velocityToRos(const msg::GnssFix& in, const std::string& frame_id,
                   geometry_msgs::msg::TwistWithCovarianceStamped* out);

// The fused state for ROS 2 consumers.
void toRos(const nav::ros::Odometry& o, int64_t t_ns, const std::string& frame_id,
           const std::string& child_frame_id, nav_msgs::msg::Odometry* out);
/// The same pose as the transform frame_id -> child_frame_id (/tf).
void toRos(const nav::ros::Odometry& o, int64_t t_ns, const std::string& frame_id,
           const std::string& child_frame_id, geometry_msgs::msg::TransformStamped* out);
/// A fused position as NavSatFix (covariance ENU, type KNOWN; status FIX).
void navSatFix(int64_t t_ns, const nav::wgs84::Geodetic& p, const Mat3& P_ned,
               const std::string& frame_id, sensor_msgs::msg::NavSatFix* out);

}  // namespace fusion::components::ros2
