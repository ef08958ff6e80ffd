#pragma once
// Scenario trajectories: a start point and a list of segments, each holding the commanded
// along-track acceleration, turn (track) rate and flight-path-angle rate for its duration. Every
// command blends from the previous segment's value with a smoothstep over the segment's
// transition time, so accelerations and body rates are continuous (no infinite jerk, IMU samples
// well defined). The true state at any time follows by integrating
//   speed' = a,  track' = r,  flight_path' = p,  (lat, lon, h)' = geodetic rate of v_n
// with RK4 in steps of at most 1 ms (the result is accurate to ~1e-10 m, far below any sensor).
// Attitude:
//   ground:      roll 0, pitch = flight path angle, yaw = track (the body points along v);
//   multicopter: yaw = track, pitch = -atan(a / g0), roll = atan(speed * r / g0) (tilts to
//                accelerate and to turn, as a rotorcraft does), climbs without pitching.
// The ideal IMU output (what an error-free IMU on the body measures) is exact for this motion:
//   w_ib_b = w_nb_b + R_bn (w_ie_n + w_en_n)
//   f_b    = R_bn (dv_n/dt + (2 w_ie_n + w_en_n) x v_n - g_n)     (WGS-84 normal gravity)
// Pure: no I/O; the scenario file is read by fusion::runtime (scenario_yaml.hpp).

#include <cstdint>
#include <string>
#include <vector>

#include "fusion/nav/rotation.hpp"
#include "fusion/nav/wgs84.hpp"

namespace fusion::sim {

using nav::Quat;
using nav::Vec3;

enum class VehicleKind { kGround, kMulticopter };

struct Segment {
  std::string type;             // stationary | accelerate | cruise | turn | climb | manoeuvre
  double duration_s = 0;        // > 0
  double accel_mps2 = 0;        // along-track acceleration
  double turn_rate_radps = 0;   // track (heading) rate, positive clockwise seen from above
  double pitch_rate_radps = 0;  // flight-path angle rate, positive climbing
  double transition_s = -1;     // blend time from the previous commands; < 0: min(1 s, T / 2)
};

struct TrajectoryConfig {
  VehicleKind vehicle = VehicleKind::kGround;
  nav::wgs84::Geodetic start;     // rad, rad, m
  double heading_rad = 0;         // initial track
  double speed_mps = 0;           // initial speed along track
  double flight_path_rad = 0;     // initial flight-path angle
  std::vector<Segment> segments;  // at least one
};

struct TruthState {
  int64_t t_ns = 0;
  nav::wgs84::Geodetic pos;
  Vec3 v_n = Vec3::Zero();
  Vec3 a_n = Vec3::Zero();  // dv_n/dt
  Quat q_nb = Quat::Identity();
  nav::EulerZYX euler;
  Vec3 w_nb_b = Vec3::Zero();
  Vec3 w_ib_b = Vec3::Zero();  // ideal gyro output
  Vec3 f_b = Vec3::Zero();     // ideal accelerometer output
  int segment = 0;             // index of the segment t falls in
};

class Trajectory {
 public:
  /// Validates (durations > 0, speed never negative, stationary segments at rest, multicopter
  /// tilt below 60 deg; the pass over the whole trajectory runs once per configuration and
  /// process, as the drivers, the recorder and the launch check build the same one) and throws
  /// estimation::ConfigError naming the segment and the rule.
  explicit Trajectory(TrajectoryConfig config);

  /// The true state at t_ns (0 = scenario start). Cheap for non-decreasing times (streams);
  /// an earlier time re-integrates from the start.
  TruthState at(int64_t t_ns);
  int64_t durationNs() const { return duration_ns_; }
  const TrajectoryConfig& config() const { return config_; }
  /// Start time of segment i in ns.

 private:
  struct Commands {
    double a = 0, r = 0, p = 0;  // acceleration, track rate, flight-path rate
    double a_dot = 0, r_dot = 0, p_dot = 0;
  };
  struct Kin {  // integrated state
    double speed = 0, track = 0, gamma = 0, lat = 0, lon = 0, h = 0;
  };
  Kin initialKin() const;  // the start state of the integration
  Commands commands(double t_s, int* segment) const;
  Kin derivative(double t_s, const Kin& k) const;
  void integrateTo(double t_s);
  TruthState evaluate(int64_t t_ns, double t_s, const Kin& k) const;

  TrajectoryConfig config_;
  std::vector<double> seg_start_s_;
  int64_t duration_ns_ = 0;
  Kin kin_;
  double kin_t_s_ = 0;
};

}  // namespace fusion::sim
