# The same vehicle as sim_sync_record.yaml, split: sensors in one process, the rest in another.
vehicle: simrec
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/short_drive.yaml, speed: 0}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/short_drive.yaml, speed: 0}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/short_drive.yaml, speed: 0}}
  sync:
    type: synchronizer
    parameters: {reference: imu, align: mag, max_wait_ms: 3000, flow_control: true}
  recorder: {type: recorder, parameters: {record: sync, output_dir: /tmp/fusion-runs, run_name: simrec}}
nodes:
  sensors: {components: [imu, mag, gnss]}
  fusion: {components: [sync, recorder]}
