#pragma once
// Scenario files: the YAML form of a simulation (fusion::sim). Loading checks every key and value
// and throws LaunchError with every problem, each as FILE:LINE:COL: KEY.PATH: RULE (got VALUE).
//
//   name: ground_drive
//   vehicle: ground                # ground | multicopter
//   seed: 1                        # random streams of all sensors derive from it
//   start: {lat_deg: 47.4, lon_deg: 8.5, alt_m: 400, heading_deg: 30, speed_mps: 0,
//           flight_path_deg: 0}
//   segments:                      # in order; commands blend over transition_s (default 1 s)
//     - {type: stationary, duration_s: 60}
//     - {type: accelerate, duration_s: 10, accel_mps2: 1.5}
//     - {type: turn, duration_s: 30, turn_rate_dps: 6}
//     - {type: climb, duration_s: 10, pitch_rate_dps: 0.5}
//   imu:
//     rate_hz: 100
//     mounting_rpy_deg: [0, 0, 0]  # sensor with respect to body (roll, pitch, yaw)
//     temperature_c: 25            # at t = 0
//     temperature_rate_cps: 0      # degC per second
//     outages: [{start_s: 100, duration_s: 2}]   # the IMU goes silent
//     clock_offset_s: 0.00037      # the stream's own clock (every sensor block takes both):
//     clock_jitter_s: 0            # sample k at k/rate_hz + offset + U(-1,1) jitter, stamped with
//                                  # that true instant (|offset| < 1 period, jitter < 1/2 period)
//     gyro:  {noise_density_dps_rthz: 0.005, bias_dps: [0.1, -0.05, 0.02],
//             random_walk_dps_per_s_rthz: 0, instability_dps: 0.002, instability_tau_s: 300,
//             scale_factor_error_ppm: [500, -300, 200],
//             misalignment_mrad: [0.5, -0.3, 0.2, 0.4, -0.1, 0.3],   # xy xz yx yz zx zy
//             temperature_coefficient_dps_per_c: [0.001, 0, 0], range_dps: 2000,
//             resolution_dps: 0}
//     accel: {the same keys with mps2 in place of dps: noise_density_mps2_rthz, bias_mps2, ...}
//   mag: {rate_hz: 50, intensity_uT: 48, inclination_deg: 64, declination_deg: 2,
//         mounting_rpy_deg: [0, 0, 0], hard_iron_uT: [0, 0, 0], scale_factor_error_ppm: [..],
//         misalignment_mrad: [..], noise_density_uT_rthz: 0.05,
//         outages: [{start_s: 100, duration_s: 20}],                  # no samples
//         steps: [{start_s: 120, duration_s: 60, offset_uT: [10, 0, 0]}]}  # a new hard iron
//   gnss: {rate_hz: 10, latency_s: 0.05, pos_std_m: [1, 1, 2], vel_std_mps: [0.05, 0.05, 0.1],
//          lever_arm_m: [0, 0, -1],
//          outages: [{start_s: 120, duration_s: 15}],
//          jumps:   [{start_s: 200, duration_s: 1, offset_ned_m: [20, 0, 0]}],
//          freezes: [{start_s: 250, duration_s: 5}],
//          constellation: {             # optional: a simulated GPS constellation (Walker
//            gps_week: 2300, gps_tow_s: 0, phase_deg: 0,   # 24/6/1); the gnss driver then
//            elevation_mask_deg: 10,                       # publishes raw epochs (GnssRaw) and
//            code_sigma_m: 1.0, range_rate_sigma_mps: 0.05,  # fixes solved from them instead
//            clock_bias_m: 3e4, clock_drift_mps: 1.5,        # of pos_std_m / jumps / freezes
//            clock_phase_psd_m2ps: 0.01, clock_frequency_psd_m2ps3: 0.04,   # receiver clock
//            few_satellites: [{start_s: 70, duration_s: 60, count: 3}]}}   # only the highest
// Every sensor block is optional (its defaults: error-free, the rates above). Fault windows are
// [start_s, start_s + duration_s) of scenario time; they go to the run's faults.csv.

#include <string>

#include "fusion/sim/sensor_sim.hpp"

namespace fusion::scenario {

struct Scenario {
  std::string file, name;
  sim::TrajectoryConfig trajectory;
  sim::ImuSimConfig imu;
  sim::MagSimConfig mag;
  sim::GnssSimConfig gnss;
};

/// Throws runtime::LaunchError (fusion/runtime/launch.hpp) with every problem found.
Scenario loadScenarioFile(const std::string& path);
Scenario loadScenarioString(const std::string& yaml, const std::string& name);

}  // namespace fusion::scenario
