#include "fusion/nav/rotation.hpp"

#include <cmath>

namespace fusion::nav {

double wrapAngle(double a) {
  double w = std::fmod(a + kPi, 2.0 * kPi);
  if (w < 0) w += 2.0 * kPi;
  return w - kPi;
}

Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

Mat3 Rx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 m;
  m << 1, 0, 0, 0, c, s, 0, -s, c;
  return m;
}

Mat3 Ry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 m;
  m << c, 0, -s, 0, 1, 0, s, 0, c;
  return m;
}

Mat3 Rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 m;
  m << c, s, 0, -s, c, 0, 0, 0, 1;
  return m;
}

Mat3 dcmFromEuler(const EulerZYX& e) {
  return (Rx(e.roll) * Ry(e.pitch) * Rz(e.yaw)).transpose();
}

EulerZYX eulerFromDcm(const Mat3& R) {
  EulerZYX e;
  const double s_pitch = std::clamp(-R(2, 0), -1.0, 1.0);
  e.pitch = std::asin(s_pitch);
  if (std::abs(s_pitch) > 1.0 - 1e-12) {
    // Gimbal lock: only yaw -/+ roll is observable; put it all in yaw.
    e.roll = 0.0;
    e.yaw = wrapAngle(std::atan2(-R(0, 1), R(1, 1)));
  } else {
    e.roll = wrapAngle(std::atan2(R(2, 1), R(2, 2)));
    e.yaw = wrapAngle(std::atan2(R(1, 0), R(0, 0)));
  }
  return e;
}

namespace {
Quat canonical(Quat q) {
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}
}  // namespace

Quat quaternionFromDcm(const Mat3& R_nb) {
  return canonical(Quat(R_nb));
}
Mat3 dcmFromQuaternion(const Quat& q_nb) {
  return q_nb.normalized().toRotationMatrix();
}
Quat quaternionFromEuler(const EulerZYX& e) {
  const Quat q = Eigen::AngleAxisd(e.yaw, Vec3::UnitZ()) *
                 Eigen::AngleAxisd(e.pitch, Vec3::UnitY()) *
                 Eigen::AngleAxisd(e.roll, Vec3::UnitX());
  return canonical(q);
}
EulerZYX eulerFromQuaternion(const Quat& q_nb) {
  return eulerFromDcm(dcmFromQuaternion(q_nb));
}

Quat quaternionFromRotationVector(const Vec3& v) {
  const double angle = v.norm();
  if (angle < 1e-8) {
    // Second-order series: exact to rounding for angles this small.
    Quat q(1.0 - angle * angle / 8.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z());
    return q.normalized();
  }
  const double s = std::sin(0.5 * angle) / angle;
  return Quat(std::cos(0.5 * angle), s * v.x(), s * v.y(), s * v.z());
}

Vec3 rotationVectorFromQuaternion(const Quat& q_in) {
  const Quat q = canonical(q_in);
  const Vec3 u = q.vec();
  const double s = u.norm();
  if (s < 1e-8) return 2.0 * u / q.w();  // small angle: angle ~ 2 s
  const double angle = 2.0 * std::atan2(s, q.w());
  return u * (angle / s);
}

Quat integrateQuaternion(const Quat& q_nb, const Vec3& w, double dt) {
  return (q_nb * quaternionFromRotationVector(w * dt)).normalized();
}

}  // namespace fusion::nav
