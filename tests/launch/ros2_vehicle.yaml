# ros2_reference.yaml's vehicle with its sensors taken from ROS 2 topics (the probe of
# tests/ros2_probe plays the drivers) and its estimates published to ROS 2 (ros2_bridge).
vehicle: r2
components:
  imu: {type: imu, parameters: {source: ros2, topic: /imu/data, frame_id: imu_link,
        reliability: reliable, gyro_noise_density_dps_rthz: 0.005,
        accel_noise_density_mps2_rthz: 0.0006}}
  mag: {type: magnetometer, parameters: {source: ros2, topic: /imu/mag, frame_id: imu_link,
        reliability: reliable, noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: ros2, topic: /fix, velocity_topic: /fix_velocity,
         frame_id: gps, reliability: reliable}}
  sync: {type: synchronizer, parameters: {lossless: on, flow_control: true}}
  local_gnss: {type: ins_filter, parameters: {aiding: gnss, beta: 0.5, alignment_s: 8}}
  local_mag: {type: ins_filter, parameters: {aiding: "mag,nhc", beta: 0.5, alignment_s: 8}}
  master:
    type: integration_filter
    parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5], mode: no_reset, rate_hz: 1}
  now: {type: nav_now}
  bridge: {type: ros2_bridge, parameters: {odom_rate_hz: 10, tf_rate_hz: 10, fix_rate_hz: 1,
           diagnostics_rate_hz: 2}}
  recorder: {type: recorder, parameters: {output_dir: /tmp/fusion-runs, run_name: ros2,
             record: "imu,mag,gnss,local_gnss/nav,local_mag/nav,master/nav"}}
nodes:
  all: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, now, bridge, recorder]}
