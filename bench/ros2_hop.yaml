# bench_ros2_hop's vehicle: tests/launch/ros2_vehicle.yaml's, with two paths from an IMU sample to
# the fused state now, side by side in one process, fed by the bench in the same run:
#   ROS 2:  sensor_msgs/Imu on /imu/data -> imu (source ros2) -> now -> ros2_bridge -> Odometry
#   native: fusion::msg::Imu on r2/imu_native -> now_native (nav_now) -> r2/now_native/nav
# Both nav_nows apply the same fused estimates (the master's, from the ROS 2-fed filters).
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
  now_native: {type: nav_now, topics: {imu: imu_native}}
  bridge: {type: ros2_bridge, parameters: {odom_rate_hz: 0, tf_rate_hz: 1, fix_rate_hz: 1}}
nodes:
  all: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, now, now_native,
                     bridge]}
