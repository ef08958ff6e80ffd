#pragma once
// A 150 s ground drive for filter tests: acceleration, turns, a hill; no stationary segment
// (filters start from a perturbed true state).
#include "fusion/sim/trajectory.hpp"

namespace fusion::test {

inline sim::TrajectoryConfig testDrive() {
  sim::TrajectoryConfig c;
  c.start = nav::wgs84::fromDegrees(47.4, 8.5, 400.0);
  c.heading_rad = 0.3;
  auto seg = [](double T, double a, double r_dps, double p_dps) {
    sim::Segment s;
    s.type = "manoeuvre";
    s.duration_s = T;
    s.accel_mps2 = a;
    s.turn_rate_radps = r_dps * nav::kDegToRad;
    s.pitch_rate_radps = p_dps * nav::kDegToRad;
    return s;
  };
  c.segments = {seg(10, 1.5, 0, 0), seg(30, 0, 0, 0),    seg(20, 0, 9, 0),    seg(10, 0, 0, 0.5),
                seg(20, 0, 0, 0),   seg(10, 0, 0, -0.5), seg(30, 0.1, -6, 0), seg(20, 0, 0, 0)};
  return c;
}

}  // namespace fusion::test
