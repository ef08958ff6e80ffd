#pragma once
// The ROS 2 view of the project's sensor and estimate streams: the standard messages a ROS 2
// robot publishes for the same data, so that Foxglove, Lichtblick or PlotJuggler show them with
// their own panels (the conversions of components/common/ros2_convert):
//   Imu           -> sensor_msgs/msg/Imu (FLU, frame imu_link)
//   MagneticField -> sensor_msgs/msg/MagneticField (FLU, imu_link, tesla)
//   GnssFix       -> sensor_msgs/msg/NavSatFix (gps) and, when it has a velocity,
//                    "/velocity" geometry_msgs/msg/TwistWithCovarianceStamped (ENU, gps)
//   NavState      -> sensor_msgs/msg/NavSatFix of the estimate (base_link)
// Written by the recorder's MCAP (mcap_log) and served by live_view, under /ros/<topic>.
#include <string>
#include <vector>

namespace fusion::components {

struct Ros2View {
  std::string suffix;     // after /ros/<topic>: "" or "/velocity"
  std::string type_name;  // the ROS 2 wire type (its DDS name)
};
/// The views of a wire type (none for a type without one).
std::vector<Ros2View> ros2Views(const std::string& type_name);
/// The CDR bytes of each view of a sample (ros2Views' order); "" where a view has nothing for
/// this sample (a fix without velocity, a "no estimate" marker).
std::vector<std::string> ros2ViewBytes(const std::string& type_name, const void* sample);

}  // namespace fusion::components
