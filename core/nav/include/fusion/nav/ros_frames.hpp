#pragma once
// The frame conventions of ROS (REP-103, REP-105) against the framework's, as maths only:
//   body    the framework FRD (x forward, y right, z down); ROS base_link FLU (x forward, y left,
//           z up): FLU = diag(1, -1, -1) FRD, the same matrix both ways;
//   world   the framework NED; ROS ENU (x east, y north, z up): ENU = [[0 1 0] [1 0 0] [0 0 -1]]
//           NED, the same matrix both ways;
//   map     a local ENU plane at an origin (lat, lon, h): REP-105's `map` / `odom`, the pose of
//           base_link in it, exact on the ellipsoid (through ECEF), not a flat-earth sketch.
// Covariances rotate as R P R^T; an attitude error is a small rotation vector, so it rotates as
// a vector. The message mapping (sensor_msgs, nav_msgs) is in components/common/ros2_convert.
#include <Eigen/Dense>

#include "fusion/nav/ins_ekf.hpp"
#include "fusion/nav/wgs84.hpp"

namespace fusion::nav::ros {

/// FLU <- FRD (its own inverse).
const Mat3& fluFromFrd();
/// ENU <- NED (its own inverse).
const Mat3& enuFromNed();

/// A body-to-world rotation between the conventions: q_enu_flu from q_ned_frd, and back.
Quat enuFluFromNedFrd(const Quat& q_nb);
Quat nedFrdFromEnuFlu(const Quat& q_enu_flu);

/// R P R^T, symmetrized (rounding leaves no asymmetry for a consumer to trip over).
template <int N>
Eigen::Matrix<double, N, N> rotateCovariance(const Eigen::Matrix<double, N, N>& R,
                                             const Eigen::Matrix<double, N, N>& P) {
  const Eigen::Matrix<double, N, N> Q = R * P * R.transpose();
  return 0.5 * (Q + Q.transpose());
}

/// A local ENU plane at `origin` (REP-105's map or odom).
class LocalEnu {
 public:
  explicit LocalEnu(const wgs84::Geodetic& origin);
  /// Position of a point in the plane (m, ENU at the origin).
  Vec3 position(const wgs84::Geodetic& p) const;
  /// ENU-at-origin <- NED-at-p: the rotation that takes a vector (or an error) in the local NED
  /// of p into the plane's axes.
  Mat3 fromNedAt(const wgs84::Geodetic& p) const;
  const wgs84::Geodetic& origin() const { return origin_; }

 private:
  wgs84::Geodetic origin_;
  Vec3 r0_e_;
  Mat3 C_enu_e_;
};

/// The fused state as REP-105 odometry: pose of base_link (FLU) in a local ENU plane, twist in
/// base_link, both with 6x6 covariances (x, y, z, rotation about x, y, z; row-major) taken from
/// the 15-state error covariance (NED position, NED velocity, NED attitude error psi):
///   pose:  [r, psi] rotated into the plane's axes (the attitude error as a rotation vector in
///          the plane's frame, the frame of the pose);
///   twist: v_b = C_bn v_n, linearized: d v_b = C_bn dv + C_bn [v_n x] psi, then FLU; the
///          angular rate (measured, not estimated: w_ib_b - b_g) with the variance given.
struct Odometry {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();  // map <- base_link (FLU)
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Vec3 linear_velocity = Vec3::Zero();   // base_link
  Vec3 angular_velocity = Vec3::Zero();  // base_link
  Eigen::Matrix<double, 6, 6> twist_covariance = Eigen::Matrix<double, 6, 6>::Zero();
};
/// w_b_frd: the body rate in FRD (rad/s); var_w: its covariance (FRD).
Odometry toOdometry(const LocalEnu& plane, const InsState& s, const InsEkf::Cov& P,
                    const Vec3& w_b_frd, const Mat3& var_w);

}  // namespace fusion::nav::ros
