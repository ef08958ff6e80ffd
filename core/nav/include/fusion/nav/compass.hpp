#pragma once
// Tilt-compensated magnetic compass (the seed lecture's method), as pure functions.
//
// Conventions: body FRD, navigation NED. At rest the accelerometer measures specific force
// f_b = C_bn (0, 0, -g) = g (sin th, -sin ph cos th, -cos ph cos th), so
//   roll  ph = atan2(-f_y, -f_z),   pitch th = atan2(f_x, sqrt(f_y^2 + f_z^2)).
// The magnetometer measures m_b = Rx(ph) Ry(th) Rz(psi) B_n with B_n = B (cos I, 0, sin I) in a
// magnetic-north NED frame (I: inclination, the seed's "delta"). Levelling it,
//   B_level = Ry(-th) Rx(-ph) m_b = Rz(psi) B_n = B (cos I cos psi, -cos I sin psi, sin I),
// gives the magnetic heading psi_m = atan2(-B_level_y, B_level_x); the true heading adds the
// declination (east positive). Headings are clockwise from north, wrapped to [-pi, pi).

#include "fusion/estimation/status.hpp"
#include "fusion/nav/rotation.hpp"

namespace fusion::nav {

using estimation::Status;

struct Tilt {
  double roll_rad = 0, pitch_rad = 0;
};

/// Roll and pitch from a specific-force sample. kNonFinite for NaN/inf; kRankDeficient when
/// |f_b| is below min_norm_mps2 (free fall: no gravity direction to level with).
Status tiltFromAccelerometer(const Vec3& f_b_mps2, Tilt& out, double min_norm_mps2 = 1e-3);

struct CompassSolution {
  double heading_rad = 0;           // true heading (magnetic + declination)
  double magnetic_heading_rad = 0;  // from magnetic north
  Tilt tilt;                        // the roll and pitch used to level the magnetometer
  Vec3 m_level = Vec3::Zero();      // B_corrected = Ry(-pitch) Rx(-roll) m_b
  double field_norm = 0;            // |m_b|, in the magnetometer's unit
  double inclination_rad = 0;       // atan2(B_level_z, |B_level horizontal|), positive down
};

/// Heading from a known tilt (e.g. a complementary-filtered one) and a magnetometer sample.
/// kNonFinite for NaN/inf; kRankDeficient when the horizontal field is too weak to give a
/// direction (below 1e-9 of the field norm, e.g. at a magnetic pole or with a zero vector).
Status headingFromTilt(const Tilt& tilt, const Vec3& m_b, double declination_rad,
                       CompassSolution& out);

/// The seed's compass: tilt from the accelerometer, then headingFromTilt().
Status tiltCompensatedHeading(const Vec3& f_b_mps2, const Vec3& m_b, double declination_rad,
                              CompassSolution& out);

}  // namespace fusion::nav
