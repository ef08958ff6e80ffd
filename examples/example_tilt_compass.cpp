// The seed's tilt-compensated compass: roll and pitch from the accelerometer, the magnetometer
// levelled by B_corrected = Ry(-pitch) Rx(-roll) B_p, heading from its horizontal part, plus the
// declination. Sensor readings are synthesized at a few orientations from the seed's
// G_p = Rx Ry Rz G_r, B_p = Rx Ry Rz B_r.
#include <cmath>

#include <cstdio>
#include "example_check.hpp"

#include "fusion/nav/compass.hpp"

using namespace fusion::nav;

int main() {
  const double inclination = 49.4 * kDegToRad;  // magnetic dip (Oslo ~ 73 deg, Japan ~ 49 deg)
  const double declination = -7.5 * kDegToRad;  // east positive
  const double field_uT = 46.0, g = 9.80665;
  struct Orientation {
    double yaw_deg, pitch_deg, roll_deg;
  } cases[] = {{0, 0, 0},     {45, 10, -5},   {90, -20, 30},   {135, 45, 10},
               {-170, 5, 60}, {-90, 70, -20}, {-30, -45, -150}};
  fusion::examples::Checks check;
  std::printf("Tilt-compensated compass (inclination %.1f deg, declination %.1f deg)\n",
              inclination * kRadToDeg, declination * kRadToDeg);
  std::printf("  %8s %8s %8s | %9s %9s %9s | %12s %11s\n", "yaw", "pitch", "roll", "roll_est",
              "pitch_est", "true_hdg", "err_hdg_deg", "naive_hdg");
  for (const auto& c : cases) {
    const double yaw = c.yaw_deg * kDegToRad, pitch = c.pitch_deg * kDegToRad,
                 roll = c.roll_deg * kDegToRad;
    const Mat3 C_bn = Rx(roll) * Ry(pitch) * Rz(yaw);
    const Vec3 G_p = C_bn * Vec3(0, 0, -g);  // specific force at rest
    const Vec3 B_p = C_bn * (field_uT * Vec3(std::cos(inclination), 0, std::sin(inclination)));
    CompassSolution s, naive;
    const Status st = tiltCompensatedHeading(G_p, B_p, declination, s);
    headingFromTilt(Tilt{0, 0}, B_p, declination, naive);
    const double expected = wrapAngle(yaw + declination);
    const double err = wrapAngle(s.heading_rad - expected) * kRadToDeg;
    std::printf("  %8.1f %8.1f %8.1f | %9.3f %9.3f %9.3f | %12.2e %11.3f\n", c.yaw_deg, c.pitch_deg,
                c.roll_deg, s.tilt.roll_rad * kRadToDeg, s.tilt.pitch_rad * kRadToDeg,
                s.heading_rad * kRadToDeg, err, naive.heading_rad * kRadToDeg);
    check(st == Status::kOk && std::abs(err) <= 1e-9, "heading recovered to 1e-9 deg");
  }
  std::printf("  (naive_hdg: the heading without tilt compensation)\n");
  return check.finish();
}
