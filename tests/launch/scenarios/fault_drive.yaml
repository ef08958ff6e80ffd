# A 150 s drive for the network-fault test (tests/system/network_faults.sh): 12 s stationary
# (alignment), then accelerations, turns, a climb and cruises, so that every fault falls while the
# vehicle moves. No GNSS outage of its own: every gap in the fused output is the network's.
name: fault_drive
vehicle: ground
seed: 5
start: {lat_deg: 47.3977, lon_deg: 8.5456, alt_m: 488.0, heading_deg: 30.0}
segments:
  - {type: stationary, duration_s: 12}
  - {type: accelerate, duration_s: 8, accel_mps2: 1.5}
  - {type: turn, duration_s: 20, turn_rate_dps: 6}
  - {type: cruise, duration_s: 20}
  - {type: turn, duration_s: 25, turn_rate_dps: -5}
  - {type: climb, duration_s: 10, pitch_rate_dps: 0.4}
  - {type: cruise, duration_s: 20}
  - {type: turn, duration_s: 20, turn_rate_dps: 4}
  - {type: cruise, duration_s: 15}
imu:
  rate_hz: 100
  gyro: {noise_density_dps_rthz: 0.005, bias_dps: [0.02, -0.01, 0.015]}
  accel: {noise_density_mps2_rthz: 0.0006, bias_mps2: [0.02, -0.015, 0.03]}
mag: {rate_hz: 50, intensity_uT: 48, inclination_deg: 63.5, declination_deg: 2.8,
      noise_density_uT_rthz: 0.05}
gnss:
  rate_hz: 10
  latency_s: 0.08
