# The reference of the ROS 2 probe test (tests/ros2_probe): the clocked short drive through the
# native drivers, deterministic (speed 0, lossless), its sensors and estimates recorded. The probe
# then publishes the recorded sensor samples as a ROS 2 driver would, to ros2_vehicle.yaml.
vehicle: r2
components:
  imu: {type: imu, parameters: {source: sim, scenario: scenarios/short_drive_clocks.yaml, speed: 0,
        gyro_noise_density_dps_rthz: 0.005, accel_noise_density_mps2_rthz: 0.0006}}
  mag: {type: magnetometer, parameters: {source: sim, scenario: scenarios/short_drive_clocks.yaml,
        speed: 0, noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: sim, scenario: scenarios/short_drive_clocks.yaml, speed: 0}}
  sync: {type: synchronizer, parameters: {lossless: on, flow_control: true}}
  local_gnss: {type: ins_filter, parameters: {aiding: gnss, beta: 0.5, alignment_s: 8}}
  local_mag: {type: ins_filter, parameters: {aiding: "mag,nhc", beta: 0.5, alignment_s: 8}}
  master:
    type: integration_filter
    parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5], mode: no_reset, rate_hz: 1}
  recorder: {type: recorder, parameters: {output_dir: /tmp/fusion-runs, run_name: reference,
             record: "imu,mag,gnss,local_gnss/nav,local_mag/nav,master/nav"}}
nodes:
  all: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, recorder]}
