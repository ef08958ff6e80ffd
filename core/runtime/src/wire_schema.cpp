#include "fusion/runtime/wire_schema.hpp"

#include <cctype>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <vector>

#include "fusion/runtime/wire_types.hpp"
#include "wire_support.hpp"

namespace fusion::runtime {

namespace detail {
extern const char* const kFusionMsgsIdl;  // fusion_msgs_idl.cpp, generated from the IDL
}

namespace {

// The fields of the ROS 2 (Humble) standard messages this framework speaks, as in their .msg
// files without the comments. A field's type is a primitive, pkg/Type, or Type of the same
// package.
const std::map<std::string, std::string>& rosMsgs() {
  static const std::map<std::string, std::string> m = {
      {"builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"},
      {"std_msgs/msg/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"},
      {"geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs/msg/Point", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs/msg/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"},
      {"geometry_msgs/msg/Pose", "Point position\nQuaternion orientation\n"},
      {"geometry_msgs/msg/PoseWithCovariance", "Pose pose\nfloat64[36] covariance\n"},
      {"geometry_msgs/msg/Twist", "Vector3 linear\nVector3 angular\n"},
      {"geometry_msgs/msg/TwistWithCovariance", "Twist twist\nfloat64[36] covariance\n"},
      {"geometry_msgs/msg/Transform", "Vector3 translation\nQuaternion rotation\n"},
      {"geometry_msgs/msg/TwistWithCovarianceStamped",
       "std_msgs/Header header\nTwistWithCovariance twist\n"},
      {"geometry_msgs/msg/PoseWithCovarianceStamped",
       "std_msgs/Header header\nPoseWithCovariance pose\n"},
      {"geometry_msgs/msg/PoseStamped", "std_msgs/Header header\nPose pose\n"},
      {"geometry_msgs/msg/TwistStamped", "std_msgs/Header header\nTwist twist\n"},
      {"geometry_msgs/msg/Vector3Stamped", "std_msgs/Header header\nVector3 vector\n"},
      {"geometry_msgs/msg/PointStamped", "std_msgs/Header header\nPoint point\n"},
      {"geometry_msgs/msg/QuaternionStamped", "std_msgs/Header header\nQuaternion quaternion\n"},
      {"geometry_msgs/msg/TransformStamped",
       "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"},
      {"nav_msgs/msg/Odometry",
       "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
       "geometry_msgs/TwistWithCovariance twist\n"},
      {"sensor_msgs/msg/Imu",
       "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
       "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
       "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
       "float64[9] linear_acceleration_covariance\n"},
      {"sensor_msgs/msg/MagneticField",
       "std_msgs/Header header\ngeometry_msgs/Vector3 magnetic_field\n"
       "float64[9] magnetic_field_covariance\n"},
      {"sensor_msgs/msg/NavSatStatus",
       "int8 STATUS_NO_FIX = -1\nint8 STATUS_FIX = 0\nint8 STATUS_SBAS_FIX = 1\n"
       "int8 STATUS_GBAS_FIX = 2\nint8 status\nuint16 SERVICE_GPS = 1\nuint16 SERVICE_GLONASS = 2\n"
       "uint16 SERVICE_COMPASS = 4\nuint16 SERVICE_GALILEO = 8\nuint16 service\n"},
      {"sensor_msgs/msg/NavSatFix",
       "std_msgs/Header header\nNavSatStatus status\nfloat64 latitude\nfloat64 longitude\n"
       "float64 altitude\nfloat64[9] position_covariance\nuint8 COVARIANCE_TYPE_UNKNOWN = 0\n"
       "uint8 COVARIANCE_TYPE_APPROXIMATED = 1\nuint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2\n"
       "uint8 COVARIANCE_TYPE_KNOWN = 3\nuint8 position_covariance_type\n"},
      {"tf2_msgs/msg/TFMessage", "geometry_msgs/TransformStamped[] transforms\n"},
      {"diagnostic_msgs/msg/KeyValue", "string key\nstring value\n"},
      {"diagnostic_msgs/msg/DiagnosticStatus",
       "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\n"
       "string message\nstring hardware_id\nKeyValue[] values\n"},
      {"diagnostic_msgs/msg/DiagnosticArray",
       "std_msgs/Header header\nDiagnosticStatus[] status\n"},
  };
  return m;
}

// The message types a definition's fields use, as rosbag2 names them: pkg/Type (a bare Type is
// of the definition's own package), sorted.
std::set<std::string> dependencies(const std::string& name, const std::string& text) {
  static const std::set<std::string> primitives = {
      "bool",  "byte",   "char",  "float32", "float64", "int8",   "uint8",
      "int16", "uint16", "int32", "uint32",  "int64",   "uint64", "string"};
  const std::string pkg = name.substr(0, name.find('/'));
  std::set<std::string> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    const std::string line = text.substr(at, end - at);
    at = end == std::string::npos ? text.size() : end + 1;
    std::string type = line.substr(0, line.find(' '));
    if (const std::size_t b = type.find('['); b != std::string::npos) type = type.substr(0, b);
    if (type.empty() || primitives.count(type)) continue;
    out.insert(type.find('/') == std::string::npos ? pkg + "/" + type : type);
  }
  return out;
}

// pkg/Type -> pkg/msg/Type (the table's key).
std::string fullName(const std::string& dep) {
  const std::size_t slash = dep.find('/');
  return dep.substr(0, slash) + "/msg/" + dep.substr(slash + 1);
}

// rosbag2's form (rosbag2_storage_mcap): the type's text, then each dependency not written yet,
// depth first in sorted order, after a newline, 80 '=' and `MSG: pkg/Type`.
std::string ros2msgText(const std::string& name) {
  std::set<std::string> seen;
  std::function<std::string(const std::string&)> append = [&](const std::string& full) {
    std::string text = rosMsgs().at(full);
    for (const auto& dep : dependencies(full, rosMsgs().at(full)))
      if (seen.insert(dep).second)
        text += "\n" + std::string(80, '=') + "\nMSG: " + dep + "\n" + append(fullName(dep));
    return text;
  };
  return append(name);
}

// sensor_msgs::msg::dds_::Imu_ -> sensor_msgs/msg/Imu; fusion::msg::Imu -> fusion/msg/Imu.
std::string schemaName(const std::string& type_name) {
  std::string s = type_name;
  if (const std::size_t d = s.find("::dds_::"); d != std::string::npos) {
    s = s.substr(0, d) + "::" + s.substr(d + 8);
    if (!s.empty() && s.back() == '_') s.pop_back();
  }
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

eprosima::fastdds::dds::TopicDataType& support(const std::string& type_name) {
  thread_local std::map<std::string, std::unique_ptr<eprosima::fastdds::dds::TopicDataType>> types;
  auto& t = types[type_name];
  if (!t) t.reset(makeTypeSupport(type_name));
  return *t;
}

}  // namespace

bool wireSchema(const std::string& type_name, WireSchema* out) {
  if (!isWireType(type_name)) return false;
  const std::string name = schemaName(type_name);
  if (isRos2Type(type_name)) {
    if (!rosMsgs().count(name)) return false;
    *out = {name, "ros2msg", ros2msgText(name)};
    return true;
  }
  if (type_name == WireTraits<msg::Heartbeat>::name || name.rfind("fusion/msg/", 0) == 0) {
    *out = {name, "ros2idl",
            std::string(80, '=') + "\nIDL: " + name + "\n" + detail::kFusionMsgsIdl};
    return true;
  }
  return false;
}

std::string wireTypeOfSchema(const std::string& schema_name) {
  for (const auto& t : wireTypeNames())
    if (schemaName(t) == schema_name) return t;
  return "";
}

std::shared_ptr<void> newSample(const std::string& type_name) {
  return makeSample(type_name);
}

std::string serializeSample(const std::string& type_name, const void* data) {
  auto& ts = support(type_name);
  void* d = const_cast<void*>(data);  // Fast DDS 2.9's signatures; nothing is changed
  eprosima::fastrtps::rtps::SerializedPayload_t payload(ts.getSerializedSizeProvider(d)());
  if (!ts.serialize(d, &payload))
    throw std::runtime_error("cannot serialize a sample of " + type_name);
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

bool deserializeSample(const std::string& type_name, const uint8_t* bytes, std::size_t size,
                       void* data) {
  if (size < 4 || size > (std::size_t{1} << 30)) return false;
  auto& ts = support(type_name);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(size));
  std::memcpy(payload.data, bytes, size);
  payload.length = static_cast<uint32_t>(size);
  const bool ok = ts.deserialize(&payload, data);
  takeUndecodable();  // the guard's flag is for readers; the answer here is `ok`
  return ok;
}

}  // namespace fusion::runtime
