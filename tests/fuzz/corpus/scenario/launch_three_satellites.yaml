# A 160 s drive under a simulated GPS constellation, with only the three highest satellites in
# view for 60 s: no single-point fix then, while a tightly coupled filter keeps fusing.
name: three_satellites
vehicle: ground
seed: 11
start: {lat_deg: 47.3977, lon_deg: 8.5456, alt_m: 488.0, heading_deg: 30.0}
segments:
  - {type: stationary, duration_s: 15}
  - {type: accelerate, duration_s: 8, accel_mps2: 1.5}
  - {type: turn, duration_s: 20, turn_rate_dps: 6}
  - {type: cruise, duration_s: 20}
  - {type: turn, duration_s: 30, turn_rate_dps: -4}
  - {type: climb, duration_s: 10, pitch_rate_dps: 0.4}
  - {type: cruise, duration_s: 57}
imu:
  rate_hz: 100
  gyro: {noise_density_dps_rthz: 0.005, bias_dps: [0.02, -0.01, 0.015]}
  accel: {noise_density_mps2_rthz: 0.0006, bias_mps2: [0.02, -0.015, 0.03]}
gnss:
  rate_hz: 1
  lever_arm_m: [0.5, 0.0, -1.2]
  constellation:
    gps_week: 2300
    gps_tow_s: 302400
    code_sigma_m: 1.0
    range_rate_sigma_mps: 0.05
    few_satellites: [{start_s: 70, duration_s: 60, count: 3}]
