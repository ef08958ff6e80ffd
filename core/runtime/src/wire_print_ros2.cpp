// `fusion echo`'s one-line text of the ROS 2 messages (wire_types.cpp has the table).
#include "wire_print_ros2.hpp"

#include <sstream>

#include "fusion/runtime/wire_types.hpp"

namespace fusion::runtime {
namespace {

// ROS 2 messages, printed with ROS's field names and conventions (ENU, FLU, x y z w).
std::string rosHead(const std_msgs::msg::Header& h) {
  std::ostringstream os;
  os << "t=" << rosStampNs(h.stamp()) << " frame=" << h.frame_id();
  return os.str();
}
std::ostream& operator<<(std::ostream& os, const geometry_msgs::msg::Vector3& v) {
  return os << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
}
std::ostream& operator<<(std::ostream& os, const geometry_msgs::msg::Point& v) {
  return os << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
}
std::ostream& operator<<(std::ostream& os, const geometry_msgs::msg::Quaternion& q) {
  return os << "(x " << q.x() << ", y " << q.y() << ", z " << q.z() << ", w " << q.w() << ')';
}
template <std::size_t N>
std::string rosDiag(const std::array<double, N>& m) {
  constexpr std::size_t n = N == 36 ? 6 : 3;
  std::ostringstream os;
  os << '[';
  for (std::size_t i = 0; i < n; ++i)
    os << (i ? ", " : "") << m[i * (n + 1)];
  os << ']';
  return os.str();
}
}  // namespace

std::string print(const sensor_msgs::msg::Imu& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " angular_velocity=" << m.angular_velocity()
     << " linear_acceleration=" << m.linear_acceleration();
  if (m.orientation_covariance()[0] != -1) os << " orientation=" << m.orientation();
  os << " var_gyro=" << rosDiag(m.angular_velocity_covariance())
     << " var_accel=" << rosDiag(m.linear_acceleration_covariance());
  return os.str();
}
std::string print(const sensor_msgs::msg::MagneticField& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " magnetic_field_T=" << m.magnetic_field()
     << " var=" << rosDiag(m.magnetic_field_covariance());
  return os.str();
}
std::string print(const sensor_msgs::msg::NavSatFix& m) {
  std::ostringstream os;
  os.precision(12);
  os << rosHead(m.header()) << " status=" << int(m.status().status())
     << " service=" << m.status().service() << " lat=" << m.latitude() << " lon=" << m.longitude()
     << " alt_m=" << m.altitude() << " var_enu=" << rosDiag(m.position_covariance())
     << " cov_type=" << int(m.position_covariance_type());
  return os.str();
}
std::string print(const geometry_msgs::msg::TwistWithCovarianceStamped& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " linear=" << m.twist().twist().linear()
     << " angular=" << m.twist().twist().angular() << " var=" << rosDiag(m.twist().covariance());
  return os.str();
}
std::string print(const geometry_msgs::msg::PoseWithCovarianceStamped& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " position=" << m.pose().pose().position()
     << " orientation=" << m.pose().pose().orientation()
     << " var=" << rosDiag(m.pose().covariance());
  return os.str();
}
std::string print(const geometry_msgs::msg::PoseStamped& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " position=" << m.pose().position()
     << " orientation=" << m.pose().orientation();
  return os.str();
}
std::string print(const geometry_msgs::msg::TwistStamped& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " linear=" << m.twist().linear()
     << " angular=" << m.twist().angular();
  return os.str();
}
std::string print(const geometry_msgs::msg::Vector3Stamped& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " vector=" << m.vector();
  return os.str();
}
std::string print(const geometry_msgs::msg::PointStamped& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " point=" << m.point();
  return os.str();
}
std::string print(const geometry_msgs::msg::QuaternionStamped& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " quaternion=" << m.quaternion();
  return os.str();
}
std::string print(const geometry_msgs::msg::TransformStamped& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " child=" << m.child_frame_id()
     << " translation=" << m.transform().translation() << " rotation=" << m.transform().rotation();
  return os.str();
}
std::string print(const nav_msgs::msg::Odometry& m) {
  std::ostringstream os;
  os.precision(9);
  os << rosHead(m.header()) << " child=" << m.child_frame_id()
     << " position=" << m.pose().pose().position()
     << " orientation=" << m.pose().pose().orientation() << " linear=" << m.twist().twist().linear()
     << " angular=" << m.twist().twist().angular() << " var_pose=" << rosDiag(m.pose().covariance())
     << " var_twist=" << rosDiag(m.twist().covariance());
  return os.str();
}
std::string print(const tf2_msgs::msg::TFMessage& m) {
  std::ostringstream os;
  os.precision(9);
  os << "transforms=" << m.transforms().size();
  for (const auto& t : m.transforms())
    os << "\n  " << rosHead(t.header()) << " child=" << t.child_frame_id()
       << " translation=" << t.transform().translation()
       << " rotation=" << t.transform().rotation();
  return os.str();
}
std::string print(const diagnostic_msgs::msg::DiagnosticArray& m) {
  std::ostringstream os;
  os << rosHead(m.header()) << " status=" << m.status().size();
  for (const auto& st : m.status()) {
    os << "\n  " << st.name() << " level=" << int(st.level()) << " \"" << st.message() << '"';
    for (const auto& kv : st.values())
      os << ' ' << kv.key() << '=' << kv.value();
  }
  return os.str();
}

std::string print(const rmw_dds_common::msg::ParticipantEntitiesInfo& m) {
  std::ostringstream os;
  os << "nodes=" << m.node_entities_info_seq().size();
  for (const auto& n : m.node_entities_info_seq())
    os << "\n  " << n.node_namespace() << (n.node_namespace() == "/" ? "" : "/") << n.node_name()
       << " readers=" << n.reader_gid_seq().size() << " writers=" << n.writer_gid_seq().size();
  return os.str();
}

}  // namespace fusion::runtime
