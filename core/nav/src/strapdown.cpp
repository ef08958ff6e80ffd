#include "fusion/nav/strapdown.hpp"

#include <cmath>

namespace fusion::nav {

using wgs84::Geodetic;

Vec3 earthRateNed(double lat_rad) {
  return {wgs84::kEarthRate_radps * std::cos(lat_rad), 0.0,
          -wgs84::kEarthRate_radps * std::sin(lat_rad)};
}

Vec3 transportRateNed(const Geodetic& pos, const Vec3& v_n) {
  const double rn = wgs84::transverseRadius(pos.lat_rad) + pos.h_m;
  const double rm = wgs84::meridianRadius(pos.lat_rad) + pos.h_m;
  return {v_n.y() / rn, -v_n.x() / rm, -v_n.y() * std::tan(pos.lat_rad) / rn};
}

Vec3 geodeticRate(const Geodetic& pos, const Vec3& v_n) {
  const double rn = wgs84::transverseRadius(pos.lat_rad) + pos.h_m;
  const double rm = wgs84::meridianRadius(pos.lat_rad) + pos.h_m;
  return {v_n.x() / rm, v_n.y() / (rn * std::cos(pos.lat_rad)), -v_n.z()};
}

namespace {
Geodetic advance(const Geodetic& p, const Vec3& rate, double dt) {
  return {p.lat_rad + rate.x() * dt, p.lon_rad + rate.y() * dt, p.h_m + rate.z() * dt};
}
}  // namespace

void strapdownStep(InsState& s, const InertialSample& a, const InertialSample& b, double dt) {
  // Midpoint navigation-frame quantities, from a first-order prediction of the midpoint state.
  const Vec3 w_ie0 = earthRateNed(s.pos.lat_rad);
  const Vec3 w_en0 = transportRateNed(s.pos, s.v_n);
  const Mat3 R0 = s.q_nb.toRotationMatrix();
  const Vec3 g0 = wgs84::gravityNed(s.pos.lat_rad, s.pos.h_m);
  const Vec3 vdot0 = R0 * a.f_b - (2.0 * w_ie0 + w_en0).cross(s.v_n) + g0;
  const Vec3 v_mid = s.v_n + 0.5 * dt * vdot0;
  const Geodetic p_mid = advance(s.pos, geodeticRate(s.pos, s.v_n), 0.5 * dt);
  const Vec3 w_ie = earthRateNed(p_mid.lat_rad);
  const Vec3 w_en = transportRateNed(p_mid, v_mid);
  const Vec3 g = wgs84::gravityNed(p_mid.lat_rad, p_mid.h_m);

  // Attitude: body increment with coning, navigation-frame rotation over the step.
  const Vec3 dtheta_b =
      0.5 * (a.w_ib_b + b.w_ib_b) * dt + a.w_ib_b.cross(b.w_ib_b) * dt * dt / 12.0;
  const Quat q_body = quaternionFromRotationVector(dtheta_b);
  const Quat q_nav = quaternionFromRotationVector(-(w_ie + w_en) * dt);
  Quat q1 = q_nav * s.q_nb * q_body;
  q1.normalize();
  const Mat3 R1 = q1.toRotationMatrix();

  // Velocity: specific force by the trapezoid over both attitudes; Coriolis and gravity at mid.
  const Vec3 f_n = 0.5 * (R0 * a.f_b + R1 * b.f_b);
  const Vec3 v1 = s.v_n + (f_n - (2.0 * w_ie + w_en).cross(v_mid) + g) * dt;

  // Position: the rate at the midpoint with the mean velocity.
  const Vec3 v_mean = 0.5 * (s.v_n + v1);
  s.pos = advance(s.pos, geodeticRate(p_mid, v_mean), dt);
  s.v_n = v1;
  s.q_nb = q1;
}

}  // namespace fusion::nav
