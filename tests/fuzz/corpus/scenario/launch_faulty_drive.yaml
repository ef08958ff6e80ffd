# The short test drive (short_drive.yaml, 60 s) with the faults a sensor can have besides NaN and
# freezes (component tests): a magnetometer step (a new hard iron of 12 uT, 20-40 s), the
# magnetometer silent (44-54 s) and the IMU silent for 0.5 s (40-40.5 s). GNSS is clean.
name: faulty_drive
vehicle: ground
seed: 5
start: {lat_deg: 47.3977, lon_deg: 8.5456, alt_m: 488.0, heading_deg: 30.0}
segments:
  - {type: stationary, duration_s: 10}
  - {type: accelerate, duration_s: 8, accel_mps2: 1.5}
  - {type: turn, duration_s: 15, turn_rate_dps: 6}
  - {type: climb, duration_s: 10, pitch_rate_dps: 0.4}
  - {type: cruise, duration_s: 17}
imu:
  rate_hz: 100
  gyro: {noise_density_dps_rthz: 0.005, bias_dps: [0.02, -0.01, 0.015]}
  accel: {noise_density_mps2_rthz: 0.0006, bias_mps2: [0.02, -0.015, 0.03]}
  outages: [{start_s: 40, duration_s: 0.5}]
mag: {rate_hz: 50, intensity_uT: 48, inclination_deg: 63.5, declination_deg: 2.8,
      noise_density_uT_rthz: 0.05,
      steps: [{start_s: 20, duration_s: 20, offset_uT: [12, 0, 0]}],
      outages: [{start_s: 44, duration_s: 10}]}
gnss:
  rate_hz: 10
  latency_s: 0.08
