# A multicopter flight, about 4 minutes: hover for alignment, climb-out, level flight, banked turns
# both ways, tilting accelerations and decelerations, a descent, and slow flight at the end, with
# a 10-s GNSS outage in a turn. Every stream on its own clock (clock_offset_s, clock_jitter_s), as on a real
# vehicle. launch_configs/multicopter.yaml flies it.
name: multicopter
vehicle: multicopter
seed: 11
start: {lat_deg: 46.5197, lon_deg: 6.6323, alt_m: 420.0, heading_deg: -90.0}
segments:
  - {type: stationary, duration_s: 40}
  - {type: accelerate, duration_s: 4, accel_mps2: 2.0}
  - {type: climb, duration_s: 5, pitch_rate_dps: 3}
  - {type: cruise, duration_s: 10}
  - {type: climb, duration_s: 5, pitch_rate_dps: -3}
  - {type: turn, duration_s: 20, turn_rate_dps: 18}
  - {type: cruise, duration_s: 15}
  - {type: accelerate, duration_s: 3, accel_mps2: 1.5}
  - {type: turn, duration_s: 25, turn_rate_dps: -12}
  - {type: cruise, duration_s: 20}
  - {type: turn, duration_s: 15, turn_rate_dps: 20}
  - {type: climb, duration_s: 6, pitch_rate_dps: -2}
  - {type: cruise, duration_s: 10}
  - {type: climb, duration_s: 6, pitch_rate_dps: 2}
  - {type: accelerate, duration_s: 5, accel_mps2: -2.0}
  - {type: turn, duration_s: 20, turn_rate_dps: -9}
  - {type: cruise, duration_s: 20}
imu:
  rate_hz: 400
  clock_offset_s: 0.00041
  gyro: {noise_density_dps_rthz: 0.01, bias_dps: [0.05, 0.03, -0.02]}
  accel: {noise_density_mps2_rthz: 0.002, bias_mps2: [0.05, 0.02, -0.04]}
mag:
  rate_hz: 100
  clock_offset_s: 0.0017
  clock_jitter_s: 0.001
  intensity_uT: 47.0
  inclination_deg: 62.0
  declination_deg: 1.9
  noise_density_uT_rthz: 0.1
gnss:
  rate_hz: 5
  clock_offset_s: 0.0029
  clock_jitter_s: 0.001
  latency_s: 0.1
  pos_std_m: [1.5, 1.5, 3.0]
  vel_std_mps: [0.1, 0.1, 0.2]
  outages: [{start_s: 118, duration_s: 10}]
