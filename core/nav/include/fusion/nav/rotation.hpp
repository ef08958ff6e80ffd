#pragma once
// Rotations with explicit conventions (DESIGN.md):
// - R_nb rotates body (FRD) vectors into the navigation frame (NED): v_n = R_nb v_b.
// - q_nb is the Hamilton unit quaternion of R_nb (Eigen::Quaterniond is Hamilton).
// - Euler ZYX: yaw psi about down, then pitch theta about the new y, then roll phi about the new
//   x; R_nb = Rz(psi)' Ry(theta)' Rx(phi)'. Euler angles are for display and configuration.
// - Rx, Ry, Rz are the seed lecture's elemental *frame* rotations (coordinate transformations):
//   Rx(a) turns the coordinates of a vector into those in a frame rotated by +a about x. So
//   C_bn = R_nb' = Rx(phi) Ry(theta) Rz(psi), as in the seed's G_p = Rx Ry Rz G_r.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fusion::nav {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

/// Angle wrapped into [-pi, pi).
double wrapAngle(double a);

/// Skew-symmetric matrix with skew(a) b = a x b.
Mat3 skew(const Vec3& a);

/// Elemental frame rotations (see the header comment).
Mat3 Rx(double angle_rad);
Mat3 Ry(double angle_rad);
Mat3 Rz(double angle_rad);

struct EulerZYX {
  double yaw = 0, pitch = 0, roll = 0;  // rad
};

Mat3 dcmFromEuler(const EulerZYX& e);
/// Euler angles of R_nb; pitch in [-pi/2, pi/2], yaw and roll in [-pi, pi). At pitch = +-90 deg
/// (gimbal lock) the roll is set to 0 and the whole rotation about down is put in yaw.
EulerZYX eulerFromDcm(const Mat3& R_nb);
Quat quaternionFromDcm(const Mat3& R_nb);  // unit, qw >= 0
Mat3 dcmFromQuaternion(const Quat& q_nb);
Quat quaternionFromEuler(const EulerZYX& e);  // unit, qw >= 0
EulerZYX eulerFromQuaternion(const Quat& q_nb);

/// exp map: the unit quaternion of a rotation by |v| about v / |v| (rotation vector in rad).
Quat quaternionFromRotationVector(const Vec3& v);
/// log map: the rotation vector of a unit quaternion, |v| in [0, pi].
Vec3 rotationVectorFromQuaternion(const Quat& q);

/// Attitude propagation over dt with a body rate w_nb_b constant over the interval (the rate of
/// the body relative to the navigation frame, in body axes): q <- q (x) exp(w dt / 2), exact for
/// a constant rate, renormalized.
Quat integrateQuaternion(const Quat& q_nb, const Vec3& w_nb_b_radps, double dt_s);

}  // namespace fusion::nav
