#include "ros2_convert.hpp"

#include <cmath>

#include "wire_eigen.hpp"

namespace fusion::components::ros2 {

namespace {
using nav::ros::enuFromNed;
using nav::ros::fluFromFrd;

geometry_msgs::msg::Quaternion rosQuat(const nav::Quat& q) {
  geometry_msgs::msg::Quaternion o;
  o.x(q.x());
  o.y(q.y());
  o.z(q.z());
  o.w(q.w());
  return o;
}
geometry_msgs::msg::Vector3 rosVec(const Vec3& v) {
  geometry_msgs::msg::Vector3 o;
  o.x(v.x());
  o.y(v.y());
  o.z(v.z());
  return o;
}
void header(int64_t t_ns, const std::string& frame_id, std_msgs::msg::Header* h) {
  h->stamp(runtime::rosTime(t_ns));
  h->frame_id(frame_id);
}
}  // namespace

std::string checkHeader(const std_msgs::msg::Header& h, const std::string& expected_frame,
                        std::string* why) {
  if (h.stamp().sec() == 0 && h.stamp().nanosec() == 0) {
    *why = "header.stamp is zero (a driver that does not stamp its samples)";
    return "zero_stamp";
  }
  if (h.stamp().nanosec() >= 1'000'000'000u) {
    *why = "header.stamp.nanosec " + std::to_string(h.stamp().nanosec()) + " is not below 1e9";
    return "malformed_stamp";
  }
  if (!expected_frame.empty() && h.frame_id() != expected_frame) {
    *why = "frame_id '" + h.frame_id() + "', not '" + expected_frame +
           "' (the parameter frame_id: another sensor's samples on this topic?)";
    return "frame_id";
  }
  return "";
}

CovarianceKind covarianceKind(const std::array<double, 9>& c) {
  if (c[0] == -1) return CovarianceKind::kNotProvided;
  bool zero = true;
  for (double v : c) {
    if (!std::isfinite(v)) return CovarianceKind::kMalformed;
    zero = zero && v == 0;
  }
  if (zero) return CovarianceKind::kUnknown;
  if (c[0] < 0 || c[4] < 0 || c[8] < 0) return CovarianceKind::kMalformed;
  return CovarianceKind::kProvided;
}

Mat3 covarianceFromRos(const std::array<double, 9>& c, const Mat3& R) {
  return nav::ros::rotateCovariance<3>(R, mat(c));
}

std::array<double, 9> covarianceToRos(const Mat3& P, const Mat3& R) {
  return array9(nav::ros::rotateCovariance<3>(R, P));
}

bool finite(const geometry_msgs::msg::Vector3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

void toRos(const msg::Imu& in, const std::string& frame_id, sensor_msgs::msg::Imu* out) {
  header(in.header().stamp_ns(), frame_id, &out->header());
  out->orientation(geometry_msgs::msg::Quaternion());  // x y z 0, w 0: no orientation
  std::array<double, 9> none{};
  none[0] = -1;
  out->orientation_covariance(none);
  out->angular_velocity(rosVec(fluFromFrd() * vec(in.angular_rate_radps())));
  out->linear_acceleration(rosVec(fluFromFrd() * vec(in.specific_force_mps2())));
  out->angular_velocity_covariance(
      covarianceToRos(mat(in.angular_rate_covariance()), fluFromFrd()));
  out->linear_acceleration_covariance(
      covarianceToRos(mat(in.specific_force_covariance()), fluFromFrd()));
}

void toRos(const msg::MagneticField& in, const std::string& frame_id,
           sensor_msgs::msg::MagneticField* out) {
  header(in.header().stamp_ns(), frame_id, &out->header());
  out->magnetic_field(rosVec(fluFromFrd() * vec(in.field_uT()) * 1e-6));  // uT -> T
  out->magnetic_field_covariance(covarianceToRos(mat(in.covariance()) * 1e-12, fluFromFrd()));
}

void toRos(const msg::GnssFix& in, const std::string& frame_id, sensor_msgs::msg::NavSatFix* out) {
  header(in.header().stamp_ns(), frame_id, &out->header());
  sensor_msgs::msg::NavSatStatus st;
  // fix_type: 0 none, 1 single, 2 float RTK, 3 fixed RTK, 4 dead reckoning.
  st.status(in.fix_type() == 0 || in.fix_type() == 4 ? int8_t{-1}
            : in.fix_type() == 1                     ? int8_t{0}
                                                     : int8_t{2});
  st.service(1);  // GPS
  out->status(st);
  out->latitude(in.lat_deg());
  out->longitude(in.lon_deg());
  out->altitude(in.alt_m());
  out->position_covariance(covarianceToRos(mat(in.position_covariance_ned()), enuFromNed()));
  out->position_covariance_type(3);  // KNOWN
}

bool velocityToRos(const msg::GnssFix& in, const std::string& frame_id,
                   geometry_msgs::msg::TwistWithCovarianceStamped* out) {
  const Vec3 v = vec(in.velocity_ned_mps());
  if (!v.allFinite()) return false;
  header(in.header().stamp_ns(), frame_id, &out->header());
  geometry_msgs::msg::TwistWithCovariance t;
  geometry_msgs::msg::Twist tw;
  tw.linear(rosVec(enuFromNed() * v));
  tw.angular(rosVec(Vec3::Zero()));
  t.twist(tw);
  std::array<double, 36> c{};
  const Mat3 P = nav::ros::rotateCovariance<3>(enuFromNed(), mat(in.velocity_covariance_ned()));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[static_cast<std::size_t>(6 * i + j)] = P(i, j);
  // The angular part is not measured: -1 on its diagonal (the sensor_msgs marker).
  for (int i = 3; i < 6; ++i)
    c[static_cast<std::size_t>(7 * i)] = -1;
  t.covariance(c);
  out->twist(t);
  return true;
}

void toRos(const nav::ros::Odometry& o, int64_t t_ns, const std::string& frame_id,
           const std::string& child_frame_id, nav_msgs::msg::Odometry* out) {
  header(t_ns, frame_id, &out->header());
  out->child_frame_id(child_frame_id);
  geometry_msgs::msg::PoseWithCovariance pose;
  geometry_msgs::msg::Point p;
  p.x(o.position.x());
  p.y(o.position.y());
  p.z(o.position.z());
  pose.pose().position(p);
  pose.pose().orientation(rosQuat(o.orientation));
  std::array<double, 36> pc{}, tc{};
  for (int i = 0; i < 36; ++i) {
    pc[static_cast<std::size_t>(i)] = o.pose_covariance(i / 6, i % 6);
    tc[static_cast<std::size_t>(i)] = o.twist_covariance(i / 6, i % 6);
  }
  pose.covariance(pc);
  out->pose(pose);
  geometry_msgs::msg::TwistWithCovariance twist;
  twist.twist().linear(rosVec(o.linear_velocity));
  twist.twist().angular(rosVec(o.angular_velocity));
  twist.covariance(tc);
  out->twist(twist);
}

void toRos(const nav::ros::Odometry& o, int64_t t_ns, const std::string& frame_id,
           const std::string& child_frame_id, geometry_msgs::msg::TransformStamped* out) {
  header(t_ns, frame_id, &out->header());
  out->child_frame_id(child_frame_id);
  out->transform().translation(rosVec(o.position));
  out->transform().rotation(rosQuat(o.orientation));
}

void navSatFix(int64_t t_ns, const nav::wgs84::Geodetic& p, const Mat3& P_ned,
               const std::string& frame_id, sensor_msgs::msg::NavSatFix* out) {
  header(t_ns, frame_id, &out->header());
  sensor_msgs::msg::NavSatStatus st;
  st.status(0);
  st.service(1);
  out->status(st);
  out->latitude(p.lat_rad * 180 / M_PI);
  out->longitude(p.lon_rad * 180 / M_PI);
  out->altitude(p.h_m);
  out->position_covariance(covarianceToRos(P_ned, enuFromNed()));
  out->position_covariance_type(3);
}

}  // namespace fusion::components::ros2
