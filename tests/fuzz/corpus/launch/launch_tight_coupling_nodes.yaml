# tight_coupling.yaml split into two processes (sensors; synchronizer, filters and recorder): the
# estimates must be byte-identical to the one-process run's.
# Tightly against loosely coupled INS/GNSS on one simulated receiver (scenarios/three_satellites:
# three satellites for 60 s): the same IMU, the same raw epochs; `loose` fuses the receiver's
# single-point fixes, `tight` its pseudoranges and range rates with the receiver clock.
vehicle: tc
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/three_satellites.yaml, speed: 0,
        gyro_noise_density_dps_rthz: 0.005, accel_noise_density_mps2_rthz: 0.0006}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/three_satellites.yaml, speed: 0}}
  sync: {type: synchronizer, parameters: {streams: "imu,gnss,gnss_raw", flow_control: true}}
  tight:
    type: ins_filter
    parameters: {aiding: gnss_raw, heading_source: gnss_course, lever_arm_m: [0.5, 0.0, -1.2],
                 raw_elevation_mask_deg: 10}
  loose:
    type: ins_filter
    parameters: {aiding: gnss, heading_source: gnss_course, lever_arm_m: [0.5, 0.0, -1.2]}
  recorder: {type: recorder, parameters: {record: "tight/nav,loose/nav,gnss,gnss_raw",
             output_dir: ../../runs, run_name: tight_coupling}}
nodes:
  sensors: {components: [imu, gnss]}
  filters: {components: [sync, tight, loose, recorder]}
