# The default vehicle, all simulated (scenarios/ground_drive.yaml): IMU, magnetometer and GNSS ->
# synchronizer -> two local filters (GNSS-aided; magnetometer-aided with the ground vehicle's
# non-holonomic constraint) -> integration filter, with
# the centralized baseline, nav_now (the fused state at IMU rate, components/nav_now) and the
# recorder. Runs as fast as the pipeline takes it (speed: 0);
# `fusion evaluate <run folder>` prints the accuracy table (the README's first command does both).
vehicle: demo
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 0,
        gyro_noise_density_dps_rthz: 0.005, accel_noise_density_mps2_rthz: 0.0006}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 0,
        iron_bias_uT: [3.0, -2.0, 1.5], noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 0}}
  # The drivers replay at speed 0: the synchronizer waits for each while its writer lives
  # (lossless: auto, components/synchronizer/README.md), whatever the machine's load.
  sync: {type: synchronizer, parameters: {flow_control: true}}
  local_gnss:
    type: ins_filter
    parameters: {aiding: gnss, beta: 0.5, lever_arm_m: [0.5, 0.0, -1.2], declination_deg: 2.8,
                 alignment_s: 50}
  local_mag:
    type: ins_filter
    parameters: {aiding: "mag,nhc", beta: 0.5, declination_deg: 2.8, alignment_s: 50}
  centralized:
    type: ins_filter
    parameters: {aiding: "gnss,mag", beta: 1.0, lever_arm_m: [0.5, 0.0, -1.2], declination_deg: 2.8,
                 alignment_s: 50, accept_resets: false}
  master:
    type: integration_filter
    parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5], mode: no_reset, rate_hz: 1}
  now: {type: nav_now}
  # nav_now publishes at the IMU's 100 Hz: recorded (and scored) at 10 Hz, 4 MB instead of 42.
  recorder: {type: recorder, parameters: {output_dir: ../runs, run_name: demo,
             record_period_s: {now/nav: 0.1}}}
# One process: its executor's two threads run the three filters, the master and nav_now on two
# cores (each component on one at a time).
nodes:
  vehicle: {threads: 2,
            components: [imu, mag, gnss, sync, local_gnss, local_mag, master, centralized, now,
                         recorder]}
