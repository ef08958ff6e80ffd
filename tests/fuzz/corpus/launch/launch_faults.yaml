# The federated vehicle on tests/launch/scenarios/faulty_drive.yaml (a magnetometer step, the
# magnetometer silent, an IMU gap), in one process, replayed as fast as possible (speed 0, flow
# control) and ended by `fusion launch --idle`: tests/integration/test_federated.cpp.
vehicle: faults
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/faulty_drive.yaml, speed: 0}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/faulty_drive.yaml,
        speed: 0, noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/faulty_drive.yaml, speed: 0}}
  sync: {type: synchronizer, parameters: {max_wait_ms: 60000, flow_control: true}}
  local_gnss: {type: ins_filter, parameters: {aiding: gnss, beta: 0.5, alignment_s: 8,
               declination_deg: 2.8}}
  local_mag: {type: ins_filter, parameters: {aiding: "mag,nhc", beta: 0.5, alignment_s: 8,
              declination_deg: 2.8}}
  master: {type: integration_filter, parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5],
           rate_hz: 1}}
  recorder: {type: recorder, parameters: {output_dir: /tmp/fusion-runs, run_name: faults}}
nodes:
  all: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, recorder]}
