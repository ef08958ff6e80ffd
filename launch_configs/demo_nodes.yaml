# The default vehicle split into processes (the sensors with the synchronizer, nav_now and the
# recorder; each local filter; the master with the centralized baseline):
# `fusion launch launch_configs/demo_nodes.yaml` runs one
# process per node here; `--node NAME` runs one node, e.g. on its own host (give each node the
# `transport` of its host, see tests/launch/two_hosts.yaml).
# The sensors stream at real time (speed: 1), as on a vehicle: 300 s of data take 300 s. With
# `--set components.{imu,mag,gnss}.parameters.speed=0` it replays as fast as the processes take it,
# lossless, with estimates byte-identical to demo.yaml's one process (docs/runtime.md).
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
  # The synchronizer's topic carries batches (what one release gives: about 100 samples at real
  # time, 1.6 on average in a fast replay): its depth counts messages.
  sync: {history_depth: 1000, durability: transient_local}
  local_gnss/nav: {history_depth: 1000, durability: transient_local}
  local_mag/nav: {history_depth: 1000, durability: transient_local}
  # The master's process to the recorder, in the sensors' process: as deep as the locals'.
  centralized/nav: {history_depth: 1000, durability: transient_local}
  master/nav: {history_depth: 1000, durability: transient_local}
  master/health: {history_depth: 5000}
  # The filters' health rows (one per update: 50 Hz for the magnetometer's) go to the recorder
  # in another process: keep-last 1 (the health role's default) would let a fast replay replace
  # rows before they are sent; 1000 did for local_mag's (the recorder shares the sensors'
  # busy process).
  local_gnss/health: {history_depth: 5000}
  local_mag/health: {history_depth: 5000}
  centralized/health: {history_depth: 5000}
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
# nav_now and the recorder read the raw IMU, a stream written a sample at a time: beside the IMU
# (as EKF2's output predictor runs) it costs no crossing. Elsewhere each of its samples costs
# wake-ups in both processes: with them in the master's process the four processes take 2-3x
# the CPU of one at real time instead of 1.4x (bench/bench_vehicle.sh, case 2).
nodes:
  sensors: {components: [imu, mag, gnss, sync, now, recorder]}
  local_gnss: {components: [local_gnss]}
  local_mag: {components: [local_mag]}
  master: {components: [master, centralized]}
