#include "fusion/nav/compass.hpp"

#include <cmath>

namespace fusion::nav {

Status tiltFromAccelerometer(const Vec3& f, Tilt& out, double min_norm) {
  if (!f.allFinite()) return Status::kNonFinite;
  if (f.norm() < min_norm) return Status::kRankDeficient;
  out.roll_rad = std::atan2(-f.y(), -f.z());
  out.pitch_rad = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  return Status::kOk;
}

Status headingFromTilt(const Tilt& tilt, const Vec3& m_b, double declination_rad,
                       CompassSolution& out) {
  if (!m_b.allFinite() || !std::isfinite(tilt.roll_rad) || !std::isfinite(tilt.pitch_rad) ||
      !std::isfinite(declination_rad))
    return Status::kNonFinite;
  const Vec3 level = Ry(-tilt.pitch_rad) * Rx(-tilt.roll_rad) * m_b;
  const double horizontal = std::hypot(level.x(), level.y());
  const double norm = m_b.norm();
  if (!(horizontal > 1e-9 * norm) || norm == 0) return Status::kRankDeficient;
  out.tilt = tilt;
  out.m_level = level;
  out.field_norm = norm;
  out.inclination_rad = std::atan2(level.z(), horizontal);
  out.magnetic_heading_rad = wrapAngle(std::atan2(-level.y(), level.x()));
  out.heading_rad = wrapAngle(out.magnetic_heading_rad + declination_rad);
  return Status::kOk;
}

Status tiltCompensatedHeading(const Vec3& f_b, const Vec3& m_b, double declination_rad,
                              CompassSolution& out) {
  Tilt tilt;
  const Status s = tiltFromAccelerometer(f_b, tilt);
  if (s != Status::kOk) return s;
  return headingFromTilt(tilt, m_b, declination_rad, out);
}

}  // namespace fusion::nav
