# The default vehicle (demo.yaml) at real time, watched live: open the URL `fusion launch` prints
# (http://127.0.0.1:8765/) for the built-in dashboard, or point Foxglove (Open connection ->
# Foxglove WebSocket) at ws://127.0.0.1:8765. The live_view serves every topic of the file and
# every heartbeat; it listens on 127.0.0.1 only (bind: and token: to change that) and publishes
# nothing into the vehicle.
vehicle: demo
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 1,
        gyro_noise_density_dps_rthz: 0.005, accel_noise_density_mps2_rthz: 0.0006}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 1,
        iron_bias_uT: [3.0, -2.0, 1.5], noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 1}}
  sync: {type: synchronizer}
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
  recorder: {type: recorder, parameters: {output_dir: ../runs, run_name: demo_live,
             record_period_s: {now/nav: 0.1}}}
  live: {type: live_view, parameters: {port: 8765}}
nodes:
  vehicle: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, centralized, now,
                         recorder, live]}
