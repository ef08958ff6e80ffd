#include "fusion/nav/ros_frames.hpp"

#include "fusion/nav/rotation.hpp"

namespace fusion::nav::ros {

using namespace error_state;

const Mat3& fluFromFrd() {
  static const Mat3 m = Vec3(1, -1, -1).asDiagonal();
  return m;
}

const Mat3& enuFromNed() {
  static const Mat3 m = (Mat3() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished();
  return m;
}

// R_enu_flu = C_enu_ned R_ned_frd C_frd_flu. Both fixed matrices are proper rotations (det +1:
// NED, ENU, FRD and FLU are all right-handed), so an attitude error rotates as a vector.
Quat enuFluFromNedFrd(const Quat& q_nb) {
  const Mat3 R = enuFromNed() * q_nb.toRotationMatrix() * fluFromFrd();
  return Quat(R).normalized();
}

Quat nedFrdFromEnuFlu(const Quat& q_enu_flu) {
  const Mat3 R = enuFromNed() * q_enu_flu.toRotationMatrix() * fluFromFrd();
  return Quat(R).normalized();
}

LocalEnu::LocalEnu(const wgs84::Geodetic& origin)
    : origin_(origin),
      r0_e_(wgs84::geodeticToEcef(origin)),
      C_enu_e_(enuFromNed() * wgs84::nedFromEcefRotation(origin.lat_rad, origin.lon_rad)) {}

Vec3 LocalEnu::position(const wgs84::Geodetic& p) const {
  return C_enu_e_ * (wgs84::geodeticToEcef(p) - r0_e_);
}

Mat3 LocalEnu::fromNedAt(const wgs84::Geodetic& p) const {
  return C_enu_e_ * wgs84::nedFromEcefRotation(p.lat_rad, p.lon_rad).transpose();
}

Odometry toOdometry(const LocalEnu& plane, const InsState& s, const InsEkf::Cov& P,
                    const Vec3& w_b_frd, const Mat3& var_w) {
  Odometry o;
  const Mat3 C = plane.fromNedAt(s.pos);  // map <- local NED of the vehicle
  o.position = plane.position(s.pos);
  o.orientation = Quat(C * s.q_nb.toRotationMatrix() * fluFromFrd()).normalized();
  // Pose: [r; psi] (NED) -> plane axes.
  Eigen::Matrix<double, 6, 6> Pp;
  Pp << P.block<3, 3>(kPosition, kPosition), P.block<3, 3>(kPosition, kAttitude),
      P.block<3, 3>(kAttitude, kPosition), P.block<3, 3>(kAttitude, kAttitude);
  Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Zero();
  T.block<3, 3>(0, 0) = C;
  T.block<3, 3>(3, 3) = C;
  o.pose_covariance = rotateCovariance<6>(T, Pp);
  // Twist: v_b (FLU) and its covariance from (dv, psi).
  const Mat3 C_bn = s.q_nb.toRotationMatrix().transpose();
  o.linear_velocity = fluFromFrd() * C_bn * s.v_n;
  Eigen::Matrix<double, 3, 6> J;
  J << fluFromFrd() * C_bn, fluFromFrd() * C_bn * skew(s.v_n);
  Eigen::Matrix<double, 6, 6> Pva;
  Pva << P.block<3, 3>(kVelocity, kVelocity), P.block<3, 3>(kVelocity, kAttitude),
      P.block<3, 3>(kAttitude, kVelocity), P.block<3, 3>(kAttitude, kAttitude);
  const Mat3 Pv = J * Pva * J.transpose();
  o.angular_velocity = fluFromFrd() * w_b_frd;
  const Mat3 Pw = fluFromFrd() * var_w * fluFromFrd();
  o.twist_covariance.setZero();
  o.twist_covariance.block<3, 3>(0, 0) = 0.5 * (Pv + Pv.transpose());
  o.twist_covariance.block<3, 3>(3, 3) = 0.5 * (Pw + Pw.transpose());
  return o;
}

}  // namespace fusion::nav::ros
