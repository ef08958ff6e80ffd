# The default vehicle split into processes (sensors, each local filter, the master with the
# centralized baseline, nav_now and the recorder): `fusion launch launch_configs/demo_nodes.yaml` runs one
# process per node here; `--node NAME` runs one node, e.g. on its own host (give each node the
# `transport` of its host, see tests/launch/two_hosts.yaml).
# The sensors stream at real time (speed: 1), as on a vehicle: lossless replay as fast as
# possible across processes is slow (docs/runtime.md, "Backpressure"). 300 s of data take 300 s.
# Otherwise as demo.yaml: the default vehicle, all simulated (scenarios/ground_drive.yaml): IMU, magnetometer and GNSS ->
# synchronizer -> two local filters (GNSS-aided; magnetometer-aided with the ground vehicle's
# non-holonomic constraint) -> integration filter, with
# the centralized baseline and the recorder.
# `fusion evaluate <run folder>` prints the accuracy table (the README's first command does both).
vehicle: demo
# Deep histories across processes: a reader that falls behind gets retransmissions instead of
# losing samples (keep-last 100 / 10 by default), so the estimates do not depend on timing.
# transient_local: a reader in a process that started later (its node took longer to come up)
# still gets the stream from its first sample. Volatile, the centralized filter of the master's
# process once missed the first synchronized samples and aligned on others (a CI run, 1 of 10).
qos:
  imu: {history_depth: 5000, durability: transient_local}
  mag: {history_depth: 5000, durability: transient_local}
  gnss: {history_depth: 1000, durability: transient_local}
  sync: {history_depth: 10000, durability: transient_local}
  local_gnss/nav: {history_depth: 1000, durability: transient_local}
  local_mag/nav: {history_depth: 1000, durability: transient_local}
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 1,
        gyro_noise_density_dps_rthz: 0.005, accel_noise_density_mps2_rthz: 0.0006}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 1,
        iron_bias_uT: [3.0, -2.0, 1.5], noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 1}}
  sync: {type: synchronizer, parameters: {max_wait_ms: 3000}}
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
  recorder: {type: recorder, parameters: {output_dir: ../runs, run_name: demo_nodes,
             record_period_s: {now/nav: 0.1}}}
nodes:
  sensors: {components: [imu, mag, gnss, sync]}
  local_gnss: {components: [local_gnss]}
  local_mag: {components: [local_mag]}
  master: {components: [master, centralized, now, recorder]}
