# sim -> synchronizer -> recorder, in one node. tests/integration runs it in one process, split
# over two (sim_sync_record_split.yaml) and at several speeds, and compares the run folders.
vehicle: simrec
components:
  imu: {type: imu, parameters: {source: sim, scenario: ../../launch_configs/scenarios/ground_drive.yaml, speed: 0, progress_period_s: 0}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: ../../launch_configs/scenarios/ground_drive.yaml, speed: 0, progress_period_s: 0}}
  gnss: {type: gnss, parameters: {source: sim, scenario: ../../launch_configs/scenarios/ground_drive.yaml, speed: 0, progress_period_s: 0}}
  sync:
    type: synchronizer
    parameters: {reference: imu, align: mag, max_wait_ms: 3000, flow_control: true}
  recorder: {type: recorder, parameters: {record: sync, output_dir: /tmp/fusion-runs, run_name: simrec}}
nodes:
  all: {components: [imu, mag, gnss, sync, recorder]}
