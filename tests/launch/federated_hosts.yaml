# The federated vehicle of federated_nodes.yaml on four hosts, for the network-fault test
# (tests/system/network_faults.sh): sensors + synchronizer on 10.201.0.1, local_gnss on
# 10.201.0.2, local_mag on 10.201.0.3, the master and the recorder on 10.201.0.4. The addresses
# exist only inside the network namespaces that script makes; shared memory is off (separate
# machines). Real time (speed 1): the faults are applied while the vehicle drives.
vehicle: fed
qos:
  imu: {history_depth: 5000}
  mag: {history_depth: 5000}
  gnss: {history_depth: 1000}
  sync: {history_depth: 10000}
  local_gnss/nav: {history_depth: 1000}
  local_mag/nav: {history_depth: 1000}
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/fault_drive.yaml, speed: 1}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/fault_drive.yaml, speed: 1,
        noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/fault_drive.yaml, speed: 1}}
  sync: {type: synchronizer, parameters: {max_wait_ms: 1000}}
  local_gnss: {type: ins_filter, parameters: {aiding: gnss, beta: 0.5, alignment_s: 8,
               declination_deg: 2.8}}
  local_mag: {type: ins_filter, parameters: {aiding: "mag,nhc", beta: 0.5, alignment_s: 8,
              declination_deg: 2.8}}
  # A controller cannot wait 10 s (the default) for a cut-off local: the master goes on without
  # one that sent nothing for 3 s of wall time.
  master: {type: integration_filter, parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5],
           rate_hz: 1, dead_after_s: 3}}
  recorder: {type: recorder, parameters: {record: "master/nav,master/health,local_gnss/nav,local_mag/nav",
             output_dir: /tmp/fusion-runs, run_name: fed}}
nodes:
  sensors:
    components: [imu, mag, gnss, sync]
    transport: {shared_memory: false, interfaces: [10.201.0.1],
                initial_peers: [10.201.0.2, 10.201.0.3, 10.201.0.4]}
  gnss_filter:
    components: [local_gnss]
    transport: {shared_memory: false, interfaces: [10.201.0.2],
                initial_peers: [10.201.0.1, 10.201.0.3, 10.201.0.4]}
  mag_filter:
    components: [local_mag]
    transport: {shared_memory: false, interfaces: [10.201.0.3],
                initial_peers: [10.201.0.1, 10.201.0.2, 10.201.0.4]}
  master:
    components: [master, recorder]
    transport: {shared_memory: false, interfaces: [10.201.0.4],
                initial_peers: [10.201.0.1, 10.201.0.2, 10.201.0.3]}
