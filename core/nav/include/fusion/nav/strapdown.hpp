#pragma once
// Strapdown inertial navigation in NED on the WGS-84 ellipsoid (Titterton & Weston ch. 3,
// Groves ch. 5): attitude, velocity and geodetic position from gyro rates w_ib_b and specific
// forces f_b, with Earth rate, transport rate, Coriolis and normal gravity.
//
//   q_nb' = q(-w_in_n dt) (x) q_nb (x) q(dtheta_b)        w_in_n = w_ie_n + w_en_n
//   v_n'  = v_n + [R_nb f_b - (2 w_ie_n + w_en_n) x v_n + g_n] dt
//   lat'  = lat + v_N / (M + h) dt,  lon' = lon + v_E / ((N + h) cos lat) dt,  h' = h - v_D dt
//
// The IMU gives point samples (rate and specific force at t_k). One step integrates from the
// sample at t_k to the one at t_k+1 treating both as linear in time: the body rotation vector
// with the coning term (w_k x w_k+1) dt^2 / 12, the specific force by the trapezoid over the
// attitudes at both ends, and the Earth and transport terms at the midpoint. Local error O(dt^3),
// so drift from the integration alone shrinks with the square of the IMU period.

#include "fusion/nav/rotation.hpp"
#include "fusion/nav/wgs84.hpp"

namespace fusion::nav {

/// Earth rotation rate in NED at a latitude: W [cos lat, 0, -sin lat].
Vec3 earthRateNed(double lat_rad);
/// Transport rate (rotation of NED over the ellipsoid): [v_E/(N+h), -v_N/(M+h), -v_E tan
/// lat/(N+h)].
Vec3 transportRateNed(const wgs84::Geodetic& pos, const Vec3& v_n);
/// Time derivative of (lat, lon, h) for a NED velocity.
Vec3 geodeticRate(const wgs84::Geodetic& pos, const Vec3& v_n);

struct InsState {
  wgs84::Geodetic pos;      // lat, lon (rad), ellipsoidal height (m)
  Vec3 v_n = Vec3::Zero();  // m/s, NED
  Quat q_nb = Quat::Identity();
};

/// One IMU point sample in body axes, SI units.
struct InertialSample {
  Vec3 w_ib_b = Vec3::Zero();  // rad/s
  Vec3 f_b = Vec3::Zero();     // m/s^2 (specific force)
};

/// Propagates s over dt_s > 0 from sample a (at the start) to sample b (at the end).
void strapdownStep(InsState& s, const InertialSample& a, const InertialSample& b, double dt_s);

}  // namespace fusion::nav
