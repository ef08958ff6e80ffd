# short_drive.yaml with every stream on its own clock, as on a real vehicle (the time-contract
# tests): IMU +0.37 ms; GNSS +3.7 ms +- 1 ms; magnetometer +1.3 ms +- 2 ms. Antenna lever arm and
# hard iron as in ground_drive.yaml, which demo.yaml's filters and magnetometer driver expect.
name: short_drive_clocks
vehicle: ground
seed: 3
start: {lat_deg: 47.3977, lon_deg: 8.5456, alt_m: 488.0, heading_deg: 30.0}
segments:
  - {type: stationary, duration_s: 10}
  - {type: accelerate, duration_s: 8, accel_mps2: 1.5}
  - {type: turn, duration_s: 15, turn_rate_dps: 6}
  - {type: climb, duration_s: 10, pitch_rate_dps: 0.4}
  - {type: cruise, duration_s: 17}
imu:
  rate_hz: 100
  clock_offset_s: 0.00037
  gyro: {noise_density_dps_rthz: 0.005, bias_dps: [0.02, -0.01, 0.015]}
  accel: {noise_density_mps2_rthz: 0.0006, bias_mps2: [0.02, -0.015, 0.03]}
mag: {rate_hz: 50, clock_offset_s: 0.0013, clock_jitter_s: 0.002, intensity_uT: 48,
      inclination_deg: 63.5, declination_deg: 2.8, noise_density_uT_rthz: 0.05,
      hard_iron_uT: [3.0, -2.0, 1.5]}   # what demo.yaml's magnetometer driver removes
gnss:
  rate_hz: 10
  clock_offset_s: 0.0037
  clock_jitter_s: 0.001
  latency_s: 0.08
  lever_arm_m: [0.5, 0.0, -1.2]   # where demo.yaml's filters expect the antenna
  outages: [{start_s: 30, duration_s: 5}]
  jumps: [{start_s: 45, duration_s: 0.5, offset_ned_m: [20, 0, 0]}]
