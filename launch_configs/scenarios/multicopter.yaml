# A multicopter flight: hover for alignment, climb-out, banked turns and a tilting acceleration.
name: multicopter
vehicle: multicopter
seed: 11
start: {lat_deg: 46.5197, lon_deg: 6.6323, alt_m: 420.0, heading_deg: -90.0}
segments:
  - {type: stationary, duration_s: 30}
  - {type: accelerate, duration_s: 4, accel_mps2: 2.0}
  - {type: climb, duration_s: 5, pitch_rate_dps: 3}
  - {type: cruise, duration_s: 10}
  - {type: climb, duration_s: 5, pitch_rate_dps: -3}
  - {type: turn, duration_s: 20, turn_rate_dps: 18}
  - {type: cruise, duration_s: 15}
  - {type: accelerate, duration_s: 4, accel_mps2: -2.0}
imu:
  rate_hz: 400
  gyro: {noise_density_dps_rthz: 0.01, bias_dps: [0.05, 0.03, -0.02]}
  accel: {noise_density_mps2_rthz: 0.002, bias_mps2: [0.05, 0.02, -0.04]}
mag: {rate_hz: 100, intensity_uT: 47.0, inclination_deg: 62.0, declination_deg: 1.9,
      noise_density_uT_rthz: 0.1}
gnss: {rate_hz: 5, latency_s: 0.1, pos_std_m: [1.5, 1.5, 3.0], vel_std_mps: [0.1, 0.1, 0.2]}
