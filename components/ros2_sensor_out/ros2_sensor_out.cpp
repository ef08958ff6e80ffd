// ros2_sensor_out: the framework's sensor streams as a ROS 2 driver publishes them, so that a
// ROS 2 stack (or the drivers' own `source: ros2`) can take them: IMU samples as sensor_msgs/Imu
// (FLU, orientation "not provided"), the magnetometer as sensor_msgs/MagneticField (tesla, FLU),
// GNSS fixes as sensor_msgs/NavSatFix (covariance ENU, type KNOWN) and their velocity as
// geometry_msgs/TwistWithCovarianceStamped (ENU; the u-blox driver's /fix_velocity). Header stamps
// are the samples' times. An input no component of the launch file publishes is simply not
// bridged.
#include "../common/ros2_convert.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;
using runtime::WireTraits;

class Ros2SensorOut : public runtime::Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "IMU, magnetometer and GNSS samples as a ROS 2 driver publishes them";
    s.params = {
        ParamSpec::String("imu_frame", "imu_link").doc("header.frame_id of the Imu messages"),
        ParamSpec::String("mag_frame", "imu_link")
            .doc("header.frame_id of the MagneticField messages"),
        ParamSpec::String("gnss_frame", "gps").doc("header.frame_id of NavSatFix and velocity"),
    };
    s.topics = {
        {"imu", Direction::kSubscribe, WireTraits<msg::Imu>::name, "imu", QosRole::kSensor,
         "IMU samples (body FRD)"},
        {"mag", Direction::kSubscribe, WireTraits<msg::MagneticField>::name, "mag",
         QosRole::kSensor, "magnetic field (body FRD, uT)"},
        {"gnss", Direction::kSubscribe, WireTraits<msg::GnssFix>::name, "gnss", QosRole::kSensor,
         "GNSS fixes (NED covariances)"},
        {"ros_imu", Direction::kPublish, WireTraits<sensor_msgs::msg::Imu>::name, "/imu/data",
         QosRole::kSensor, "sensor_msgs/Imu"},
        {"ros_mag", Direction::kPublish, WireTraits<sensor_msgs::msg::MagneticField>::name,
         "/imu/mag", QosRole::kSensor, "sensor_msgs/MagneticField"},
        {"ros_fix", Direction::kPublish, WireTraits<sensor_msgs::msg::NavSatFix>::name, "/fix",
         QosRole::kSensor, "sensor_msgs/NavSatFix"},
        {"ros_fix_velocity", Direction::kPublish,
         WireTraits<geometry_msgs::msg::TwistWithCovarianceStamped>::name, "/fix_velocity",
         QosRole::kSensor, "geometry_msgs/TwistWithCovarianceStamped, ENU"},
    };
    return s;
  }

  void configure() override {
    imu_frame_ = params().getString("imu_frame");
    mag_frame_ = params().getString("mag_frame");
    gnss_frame_ = params().getString("gnss_frame");
    imu_ = advertise<sensor_msgs::msg::Imu>("ros_imu");
    mag_ = advertise<sensor_msgs::msg::MagneticField>("ros_mag");
    fix_ = advertise<sensor_msgs::msg::NavSatFix>("ros_fix");
    vel_ = advertise<geometry_msgs::msg::TwistWithCovarianceStamped>("ros_fix_velocity");
    subscribe<msg::Imu>("imu", [this](const msg::Imu& m) {
      ros2::toRos(m, imu_frame_, &imu_msg_);
      if (imu_.publish(imu_msg_)) ++counter("imu_published");
    });
    subscribe<msg::MagneticField>("mag", [this](const msg::MagneticField& m) {
      ros2::toRos(m, mag_frame_, &mag_msg_);
      if (mag_.publish(mag_msg_)) ++counter("mag_published");
    });
    subscribe<msg::GnssFix>("gnss", [this](const msg::GnssFix& m) {
      // The velocity first: a driver that pairs them gets the fix's velocity before the fix.
      if (ros2::velocityToRos(m, gnss_frame_, &vel_msg_) && vel_.publish(vel_msg_))
        ++counter("velocity_published");
      ros2::toRos(m, gnss_frame_, &fix_msg_);
      if (fix_.publish(fix_msg_)) ++counter("fix_published");
    });
  }

 private:
  std::string imu_frame_, mag_frame_, gnss_frame_;
  runtime::Publisher<sensor_msgs::msg::Imu> imu_;
  runtime::Publisher<sensor_msgs::msg::MagneticField> mag_;
  runtime::Publisher<sensor_msgs::msg::NavSatFix> fix_;
  runtime::Publisher<geometry_msgs::msg::TwistWithCovarianceStamped> vel_;
  sensor_msgs::msg::Imu imu_msg_;
  sensor_msgs::msg::MagneticField mag_msg_;
  sensor_msgs::msg::NavSatFix fix_msg_;
  geometry_msgs::msg::TwistWithCovarianceStamped vel_msg_;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Ros2SensorOut;
FUSION_REGISTER_COMPONENT("ros2_sensor_out", Ros2SensorOut)
