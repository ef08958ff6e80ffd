#pragma once
// Every wire type as a log or a viewer names and decodes it (MCAP's ros2 profile): the ROS 2
// standard messages as `ros2msg` (their .msg fields, each dependency after a line of 80 '=' and
// `MSG: pkg/msg/Type`, as rosbag2 writes them, without the comments), the project's own types
// as `ros2idl` (idl/fusion_msgs.idl itself, under `IDL: fusion/msg/Type`); and a sample as the
// CDR bytes it travels as (the 4-byte encapsulation header first), which is what a ROS 2 bag
// stores.
#include <cstdint>
#include <memory>
#include <string>

namespace fusion::runtime {

struct WireSchema {
  std::string name;      // sensor_msgs/msg/Imu, fusion/msg/Imu
  std::string encoding;  // ros2msg or ros2idl
  std::string text;
};

/// The schema of a wire type (its DDS name: fusion::msg::Imu, sensor_msgs::msg::dds_::Imu_);
/// false for a type without one (ROS 2's discovery info).
bool wireSchema(const std::string& type_name, WireSchema* out);
/// The wire type a schema name stands for ("sensor_msgs/msg/Imu" -> its DDS name), "" if none.
std::string wireTypeOfSchema(const std::string& schema_name);

/// A default-constructed sample of the named wire type (to decode into).
std::shared_ptr<void> newSample(const std::string& type_name);
/// The CDR bytes of a sample of the named wire type.
std::string serializeSample(const std::string& type_name, const void* data);
/// Decodes CDR bytes into `data` (a sample of the type, makeSample's); false when they do not
/// decode (a truncated or malformed payload: nothing is thrown).
bool deserializeSample(const std::string& type_name, const uint8_t* bytes, std::size_t size,
                       void* data);

}  // namespace fusion::runtime
