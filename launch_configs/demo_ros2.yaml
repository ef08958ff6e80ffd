# The default vehicle (demo.yaml) speaking ROS 2 on the wire, on a machine without ROS:
#   - sim_imu, sim_mag, sim_gnss and ros2_sensor_out play the simulated sensors as ROS 2 drivers
#     do: sensor_msgs/Imu on /imu/data, MagneticField on /imu/mag, NavSatFix on /fix and
#     TwistWithCovarianceStamped on /fix_velocity (DDS topics rt/..., ROS 2's types and QoS);
#   - the drivers imu, mag and gnss take their samples from those ROS 2 topics (`source: ros2`:
#     FLU -> FRD, ENU -> NED, the messages' covariances), as they would from a robot's drivers;
#   - ros2_bridge publishes the fused state as nav_msgs/Odometry (/demo/odometry/filtered),
#     NavSatFix (/demo/fix/filtered), /tf and /diagnostics.
# On a ROS 2 robot, delete the sim_* components and ros2_sensor_out and point `topic:` at its
# drivers' topics. Run it (the drive at 10x: 30 s):
#   build/bin/fusion launch launch_configs/demo_ros2.yaml --idle 2
#   build/bin/fusion topics          # while it runs: rt/imu/data sensor_msgs::msg::dds_::Imu_ ...
#   build/bin/fusion echo /demo/odometry/filtered --count 2   # a ROS 2 name: DDS rt/...
vehicle: demo
components:
  sim_imu: {type: imu, topics: {out: sim/imu},
            parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 10,
                         gyro_noise_density_dps_rthz: 0.005, accel_noise_density_mps2_rthz: 0.0006}}
  sim_mag: {type: magnetometer, topics: {out: sim/mag},
            parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 10,
                         iron_bias_uT: [3.0, -2.0, 1.5], noise_std_uT: 0.35}}
  sim_gnss: {type: gnss, topics: {out: sim/gnss},
             parameters: {source: sim, scenario: scenarios/ground_drive.yaml, speed: 10}}
  ros2_drivers: {type: ros2_sensor_out, topics: {imu: sim/imu, mag: sim/mag, gnss: sim/gnss}}
  # The vehicle's drivers, fed by ROS 2 topics. reliable: no sample lost on the way (a ROS 2
  # driver with the sensor-data profile is best effort: leave the default, best_effort).
  imu: {type: imu, parameters: {source: ros2, topic: /imu/data, frame_id: imu_link,
                                reliability: reliable, gyro_noise_density_dps_rthz: 0.005,
                                accel_noise_density_mps2_rthz: 0.0006}}
  mag: {type: magnetometer, parameters: {source: ros2, topic: /imu/mag, frame_id: imu_link,
                                         reliability: reliable, noise_std_uT: 0.35}}
  gnss: {type: gnss, parameters: {source: ros2, topic: /fix, velocity_topic: /fix_velocity,
                                  frame_id: gps, reliability: reliable}}
  sync: {type: synchronizer, parameters: {max_wait_ms: 3000}}
  local_gnss:
    type: ins_filter
    parameters: {aiding: gnss, beta: 0.5, lever_arm_m: [0.5, 0.0, -1.2], declination_deg: 2.8,
                 alignment_s: 50}
  local_mag:
    type: ins_filter
    parameters: {aiding: "mag,nhc", beta: 0.5, declination_deg: 2.8, alignment_s: 50}
  centralized:
    type: ins_filter
    parameters: {aiding: "gnss,mag", beta: 1.0, lever_arm_m: [0.5, 0.0, -1.2], declination_deg: 2.8,
                 alignment_s: 50, accept_resets: false}
  master:
    type: integration_filter
    parameters: {locals: "local_gnss,local_mag", betas: [0.5, 0.5], mode: no_reset, rate_hz: 1}
  now: {type: nav_now}
  ros2: {type: ros2_bridge, parameters: {odom_rate_hz: 50, fix_rate_hz: 10, tf_rate_hz: 50}}
  recorder: {type: recorder, parameters: {output_dir: ../runs, run_name: demo_ros2,
             record_period_s: {now/nav: 0.1}}}
nodes:
  vehicle: {components: [sim_imu, sim_mag, sim_gnss, ros2_drivers, imu, mag, gnss, sync,
                         local_gnss, local_mag, master, centralized, now, ros2, recorder]}
