# The default vehicle split into processes (as demo_nodes.yaml), secured with DDS-Security:
# only participants with an identity signed by this vehicle's CA take part, and each node may
# publish exactly the topics its components publish and subscribe to what they subscribe to.
# Make the credentials once (they are not in the repository: the folder holds private keys):
#   build/bin/fusion security init launch_configs/demo_secure.yaml --out security/demo_secure
# then run it as demo_nodes.yaml:
#   build/bin/fusion launch launch_configs/demo_secure.yaml --duration 300 --idle 2
# and look inside with the inspecting identity (reads everything, publishes nothing):
#   build/bin/fusion topics --launch launch_configs/demo_secure.yaml
#   build/bin/fusion echo demo/gnss --count 3 --launch launch_configs/demo_secure.yaml
# A participant without credentials sees no topic and receives nothing; one with a valid
# identity but no permission cannot publish a GNSS fix, a NavState or a reset. Its estimates are
# byte-identical to demo_nodes.yaml's (tests/integration/test_security.cpp). docs/runtime.md,
# "Security", explains every key; the defaults are written out here.
vehicle: demo
security:
  directory: ../security/demo_secure   # relative to this file
  rtps: encrypt                        # every message between two nodes: AES-GCM
  protection: {sensor: none, estimate: none, command: none, health: none}  # per-sample, on top
  discovery: none
# Deep histories across processes: a reader that falls behind gets retransmissions instead of
# losing samples (keep-last 100 / 10 by default), so the estimates do not depend on timing.
# transient_local: a reader in a process that started later (its node took longer to come up)
# still gets the stream from its first sample. Volatile, the centralized filter of the master's
# process once missed the first synchronized samples and aligned on others (a CI run, 1 of 10).
qos:
  imu: {history_depth: 5000, durability: transient_local}
  mag: {history_depth: 5000, durability: transient_local}
  gnss: {history_depth: 1000, durability: transient_local}
  # The synchronizer's topic carries batches (what one release gives): its depth counts messages.
  sync: {history_depth: 1000, durability: transient_local}
  local_gnss/nav: {history_depth: 1000, durability: transient_local}
  local_mag/nav: {history_depth: 1000, durability: transient_local}
  # The master's process to the recorder, in the sensors' process: as deep as the locals'.
  centralized/nav: {history_depth: 1000, durability: transient_local}
  master/nav: {history_depth: 1000, durability: transient_local}
  now/nav: {history_depth: 5000, durability: transient_local}  # to the recorder's process
  master/health: {history_depth: 5000}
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
# A node is the unit of trust: its identity may publish what its components publish (inside a
# node the runtime lets a component publish only on its declared roles, but components of one
# process share its memory and its keys). So the recorder, which publishes nothing, runs in a
# node of its own: its identity cannot write a GNSS fix. nav_now stays beside the IMU.
nodes:
  sensors: {components: [imu, mag, gnss, sync, now]}
  recorder: {components: [recorder]}
  local_gnss: {components: [local_gnss]}
  local_mag: {components: [local_mag]}
  master: {components: [master, centralized]}
