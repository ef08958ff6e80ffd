#pragma once
// The C++ types of the wire contract (generated from idl/fusion_msgs.idl) and their names, and
// the ROS 2 standard messages (idl/ros2_msgs.idl) under ROS 2's DDS names. Components use these
// types; only the runtime sees the Fast DDS type support behind them.

#include <cstdint>
#include <string>
#include <vector>

#include "fusion_msgs.h"
#include "ros2_msgs.h"

namespace fusion::runtime {

template <class T>
struct WireTraits;  // specialized for every type of the contract

#define FUSION_WIRE_TYPE(T)                                 \
  template <>                                               \
  struct WireTraits<::fusion::msg::T> {                     \
    static constexpr const char* name = "fusion::msg::" #T; \
    static constexpr bool fusion_header = true;             \
  };
FUSION_WIRE_TYPE(Imu)
FUSION_WIRE_TYPE(MagneticField)
FUSION_WIRE_TYPE(GnssFix)
FUSION_WIRE_TYPE(GnssRaw)
FUSION_WIRE_TYPE(RawSensorSample)
FUSION_WIRE_TYPE(SyncedBatch)
FUSION_WIRE_TYPE(NavState)
FUSION_WIRE_TYPE(Heading)
FUSION_WIRE_TYPE(FilterHealth)
FUSION_WIRE_TYPE(FusionCommand)
FUSION_WIRE_TYPE(Heartbeat)
#undef FUSION_WIRE_TYPE

// ROS 2's DDS type names: `pkg/msg/Name` travels as `pkg::msg::dds_::Name_`.
#define FUSION_ROS2_TYPE(PKG, T)                                     \
  template <>                                                        \
  struct WireTraits<::PKG::msg::T> {                                 \
    static constexpr const char* name = #PKG "::msg::dds_::" #T "_"; \
    static constexpr bool fusion_header = false;                     \
  };
FUSION_ROS2_TYPE(sensor_msgs, Imu)
FUSION_ROS2_TYPE(sensor_msgs, MagneticField)
FUSION_ROS2_TYPE(sensor_msgs, NavSatFix)
FUSION_ROS2_TYPE(geometry_msgs, TwistWithCovarianceStamped)
FUSION_ROS2_TYPE(geometry_msgs, PoseWithCovarianceStamped)
FUSION_ROS2_TYPE(geometry_msgs, PoseStamped)
FUSION_ROS2_TYPE(geometry_msgs, TwistStamped)
FUSION_ROS2_TYPE(geometry_msgs, Vector3Stamped)
FUSION_ROS2_TYPE(geometry_msgs, PointStamped)
FUSION_ROS2_TYPE(geometry_msgs, QuaternionStamped)
FUSION_ROS2_TYPE(geometry_msgs, TransformStamped)
FUSION_ROS2_TYPE(nav_msgs, Odometry)
FUSION_ROS2_TYPE(tf2_msgs, TFMessage)
FUSION_ROS2_TYPE(diagnostic_msgs, DiagnosticArray)
FUSION_ROS2_TYPE(rmw_dds_common, ParticipantEntitiesInfo)
#undef FUSION_ROS2_TYPE

/// Names of every wire type (for validation and `fusion components`).
const std::vector<std::string>& wireTypeNames();
bool isWireType(const std::string& name);
/// One-line text of a sample of the named type (for `fusion echo`); data points to that type.
std::string formatSample(const std::string& type_name, const void* data);
/// True for a ROS 2 standard message (its DDS name is `pkg::msg::dds_::Name_`).
bool isRos2Type(const std::string& name);
/// What the runtime reads of every sample's header: its sample time, and the instance that
/// wrote it (nullptr for a ROS 2 message, whose header names no writer).
struct HeaderView {
  int64_t stamp_ns;
  const std::string* source;
};
/// The header accessor of the named type (resolved once, then called per sample without a
/// lookup). ROS 2 messages: header.stamp (TFMessage: its first transform's).
using HeaderAccessor = HeaderView (*)(const void* data);
HeaderAccessor headerAccessor(const std::string& type_name);
/// ROS 2 time <-> ns (a negative or out-of-range time saturates; nanosec is reduced mod 1e9).
int64_t rosStampNs(const builtin_interfaces::msg::Time& t);
builtin_interfaces::msg::Time rosTime(int64_t ns);

}  // namespace fusion::runtime
