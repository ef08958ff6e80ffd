# The default simulated ground vehicle: 60 s stationary (alignment), then a drive with
# accelerations, turns, a hill, a GNSS outage, a 20 m GNSS jump and a frozen receiver. Each sensor
# samples on its own clock (clock_offset_s, clock_jitter_s): no two streams share a grid.
# Keys: see core/scenario/include/fusion/scenario/scenario.hpp.
name: ground_drive
vehicle: ground
seed: 7
start: {lat_deg: 47.3977, lon_deg: 8.5456, alt_m: 488.0, heading_deg: 30.0, speed_mps: 0.0}
segments:
  - {type: stationary, duration_s: 60}
  - {type: accelerate, duration_s: 10, accel_mps2: 1.5}
  - {type: cruise, duration_s: 30}
  - {type: turn, duration_s: 15, turn_rate_dps: 6}
  - {type: climb, duration_s: 10, pitch_rate_dps: 0.4}
  - {type: cruise, duration_s: 30}
  - {type: climb, duration_s: 10, pitch_rate_dps: -0.4}
  - {type: turn, duration_s: 30, turn_rate_dps: -6}
  - {type: cruise, duration_s: 40}
  - {type: accelerate, duration_s: 10, accel_mps2: -1.0}
  - {type: turn, duration_s: 20, turn_rate_dps: 4.5}
  - {type: cruise, duration_s: 35}
imu:
  rate_hz: 100
  clock_offset_s: 0.00037    # every stream on its own clock, as on a real vehicle
  temperature_c: 20
  temperature_rate_cps: 0.02
  gyro: {noise_density_dps_rthz: 0.005, bias_dps: [0.02, -0.01, 0.015], instability_dps: 0.002,
         instability_tau_s: 300, scale_factor_error_ppm: [300, -200, 100],
         misalignment_mrad: [0.2, -0.1, 0.1, 0.2, -0.1, 0.1]}
  accel: {noise_density_mps2_rthz: 0.0006, bias_mps2: [0.02, -0.015, 0.03], instability_mps2: 0.001,
          instability_tau_s: 300}
mag:
  rate_hz: 50
  clock_offset_s: 0.0013
  clock_jitter_s: 0.002
  intensity_uT: 48.0
  inclination_deg: 63.5
  declination_deg: 2.8
  noise_density_uT_rthz: 0.05
  hard_iron_uT: [3.0, -2.0, 1.5]
gnss:
  rate_hz: 10
  clock_offset_s: 0.0037
  clock_jitter_s: 0.001
  latency_s: 0.05
  pos_std_m: [1.0, 1.0, 2.0]
  vel_std_mps: [0.05, 0.05, 0.1]
  lever_arm_m: [0.5, 0.0, -1.2]
  outages: [{start_s: 150, duration_s: 15}]
  jumps: [{start_s: 220, duration_s: 0.5, offset_ned_m: [20, 0, 0]}]
  freezes: [{start_s: 260, duration_s: 3}]
