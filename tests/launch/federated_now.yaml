# federated_one.yaml with nav_now, and the recorder writing the raw sensor topics beside the
# estimates: every consumer that keeps a stream's time of its own (the synchronizer, nav_now, the
# recorder), for tests/integration/test_stream_time.cpp (forged stamps into a running vehicle).
# The short scenario (60 s, 10 s stationary) at 2x real time.
vehicle: fed
# Deep histories: a reader that falls behind (a loaded machine) gets the samples retransmitted
# instead of losing them, so the estimates do not depend on timing (no flow control at 2x).
qos:
  imu: {history_depth: 5000}
  mag: {history_depth: 5000}
  gnss: {history_depth: 1000}
  sync: {history_depth: 10000}
  local_gnss/nav: {history_depth: 1000}
  local_mag/nav: {history_depth: 1000}
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/short_drive.yaml, speed: 2}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/short_drive.yaml, speed: 2,
        noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/short_drive.yaml, speed: 2}}
  sync: {type: synchronizer, parameters: {max_wait_ms: 1000}}
  local_gnss: {type: ins_filter, parameters: {aiding: gnss, beta: 0.5, alignment_s: 8,
               declination_deg: 2.8}}
  local_mag: {type: ins_filter, parameters: {aiding: "mag,nhc", beta: 0.5, alignment_s: 8,
              declination_deg: 2.8}}
  master: {type: integration_filter, parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5],
           rate_hz: 1}}
  now: {type: nav_now, topics: {fused: master/nav}}
  recorder: {type: recorder, parameters: {record: "imu,mag,gnss,master/nav,local_gnss/nav,local_mag/nav,now/nav",
             output_dir: /tmp/fusion-runs, run_name: fed}}
nodes:
  all: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, now, recorder]}
