# The default vehicle's estimators on a recorded run: its drivers replay a run folder's CSV files
# (source replay, file: RUN) or the same samples from an MCAP file (source mcap, file: FILE,
# topic: ...), set with --set by tests/mcap_interop/replay.sh. Both must give the same estimates.
vehicle: demo
components:
  imu: {type: imu, parameters: {source: replay, file: "", speed: 0,
        gyro_noise_density_dps_rthz: 0.005, accel_noise_density_mps2_rthz: 0.0006}}
  mag: {type: magnetometer, parameters: {source: replay, file: "", speed: 0, noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: replay, file: "", speed: 0}}
  sync: {type: synchronizer, parameters: {flow_control: true}}
  local_gnss:
    type: ins_filter
    parameters: {aiding: gnss, beta: 0.5, lever_arm_m: [0.5, 0.0, -1.2], declination_deg: 2.8,
                 alignment_s: 50}
  local_mag:
    type: ins_filter
    parameters: {aiding: "mag,nhc", beta: 0.5, declination_deg: 2.8, alignment_s: 50}
  master:
    type: integration_filter
    parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5], mode: no_reset, rate_hz: 1}
  recorder: {type: recorder, parameters: {output_dir: /tmp, run_name: replay}}
nodes:
  vehicle: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, recorder]}
