# sim -> synchronizer -> recorder in one process (node `all`). tests/integration compares its run
# folder with the two-process split (sim_sync_record_split.yaml) and with a 10x-real-time run.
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
  all: {components: [imu, mag, gnss, sync, recorder]}
