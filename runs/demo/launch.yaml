# effective launch configuration of this run (/work/main/launch_configs/demo.yaml)
vehicle: demo
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 0, gyro_noise_density_dps_rthz: 0.005, accel_noise_density_mps2_rthz: 0.0006}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 0, iron_bias_uT: [3.0, -2.0, 1.5], noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 0}}
  sync: {type: synchronizer, parameters: {max_wait_ms: 60000, flow_control: true}}
  local_gnss:
    type: ins_filter
    parameters: {aiding: gnss, beta: 0.5, lever_arm_m: [0.5, 0.0, -1.2], declination_deg: 2.8, alignment_s: 50, smoother_file: /work/main/runs/demo/smoother_local_gnss.bin}
  local_mag:
    type: ins_filter
    parameters: {aiding: "mag,nhc", beta: 0.5, declination_deg: 2.8, alignment_s: 50}
  centralized:
    type: ins_filter
    parameters: {aiding: "gnss,mag", beta: 1.0, lever_arm_m: [0.5, 0.0, -1.2], declination_deg: 2.8, alignment_s: 50, accept_resets: false}
  master:
    type: integration_filter
    parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5], mode: no_reset, rate_hz: 1}
  recorder: {type: recorder, parameters: {output_dir: ../runs, run_name: demo}}
nodes:
  vehicle: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, centralized, recorder]}
log_level: warn
