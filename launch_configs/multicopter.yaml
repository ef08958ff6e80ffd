# An air vehicle (a multicopter, scenarios/multicopter.yaml): IMU 400 Hz, magnetometer 100 Hz,
# GNSS 5 Hz -> synchronizer -> two local filters -> integration filter, with the centralized
# baseline, nav_now and the recorder. No non-holonomic constraint: nothing keeps an air vehicle's
# velocity along its body axes. The federated split:
# - local_gnss: INS + GNSS position and velocity. Observes position, velocity and tilt; its
#   heading only when the vehicle accelerates horizontally (weak in hover and level flight).
# - local_mag: INS + magnetometer heading. Observes heading (and, through the tilt's leak into a
#   levelled heading, a little tilt); its position and velocity are unobservable: they drift,
#   and its covariance grows with them (the master weighs it accordingly), which is what a local
#   without position aiding must do.
# The master combines the GNSS local's position with the magnetometer local's heading.
# Alignment at rest in the first 40 s of hover (alignment_s 30). `fusion evaluate` scores it;
# tests/integration/test_multicopter_mc.cpp runs it over seeds.
vehicle: copter
components:
  # The scenario's IMU noise, given to the driver (its published covariance, at the IMU's rate)
  # and to every filter (their process noise): without it the filters ran the defaults (0.005,
  # 0.0006), half and a third of the truth, and were overconfident (centralized NEES 10.7).
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/multicopter.yaml, speed: 0,
        gyro_noise_density_dps_rthz: 0.01, accel_noise_density_mps2_rthz: 0.002,
        nominal_rate_hz: 400}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/multicopter.yaml, speed: 0,
        noise_std_uT: 1.0}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/multicopter.yaml, speed: 0}}
  sync: {type: synchronizer, parameters: {flow_control: true}}
  local_gnss:
    type: ins_filter
    parameters: {aiding: gnss, beta: 0.5, declination_deg: 1.9, alignment_s: 30,
                 mag_heading_std_deg: 3, gyro_noise_density_dps_rthz: 0.01,
                 accel_noise_density_mps2_rthz: 0.002}
  local_mag:
    type: ins_filter
    parameters: {aiding: mag, beta: 0.5, declination_deg: 1.9, alignment_s: 30,
                 mag_heading_std_deg: 3, gyro_noise_density_dps_rthz: 0.01,
                 accel_noise_density_mps2_rthz: 0.002}
  centralized:
    type: ins_filter
    parameters: {aiding: "gnss,mag", beta: 1.0, declination_deg: 1.9, alignment_s: 30,
                 mag_heading_std_deg: 3, gyro_noise_density_dps_rthz: 0.01,
                 accel_noise_density_mps2_rthz: 0.002, accept_resets: false}
  master:
    type: integration_filter
    parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5], mode: no_reset, rate_hz: 1}
  now: {type: nav_now}
  recorder: {type: recorder, parameters: {output_dir: ../runs, run_name: multicopter,
             record_period_s: {now/nav: 0.1}}}
nodes:
  vehicle: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, centralized, now, recorder]}
