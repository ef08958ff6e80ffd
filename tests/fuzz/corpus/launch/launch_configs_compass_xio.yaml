# The compass on x-io's recording (../tests/data/fusion_ahrs_xio): imu and magnetometer replayed
# through their column mappings -> synchronizer -> compass -> recorder (heading_compass.csv).
# tests/component compares it with fusion_reference_output.csv (x-io Fusion's AHRS).
vehicle: xio
components:
  imu:
    type: imu
    parameters:
      source: replay
      file: ../tests/data/fusion_ahrs_xio/sensor_data.csv
      columns: {time: "Time (s)", gyro_x: "Gyroscope X (deg/s)", gyro_y: "Gyroscope Y (deg/s)",
                gyro_z: "Gyroscope Z (deg/s)", accel_x: "Accelerometer X (g)",
                accel_y: "Accelerometer Y (g)", accel_z: "Accelerometer Z (g)"}
      units: {gyro: deg/s, accel: g}
      time_unit: s
      mounting_rpy_deg: [180, 0, 0]
      speed: 0
  mag:
    type: magnetometer
    parameters:
      source: replay
      file: ../tests/data/fusion_ahrs_xio/sensor_data.csv
      columns: {time: "Time (s)", mag_x: "Magnetometer X (uT)", mag_y: "Magnetometer Y (uT)",
                mag_z: "Magnetometer Z (uT)"}
      units: {mag: uT}
      time_unit: s
      mounting_rpy_deg: [180, 0, 0]
      skip_repeated: true
      speed: 0
  sync: {type: synchronizer, parameters: {streams: "imu,mag", max_wait_ms: 3000, flow_control: true}}
  compass: {type: compass, parameters: {alpha: 0.98, field_bounds_uT: [20, 80]}}
  recorder: {type: recorder, parameters: {record: compass/heading, output_dir: ../runs, run_name: compass_xio}}
nodes:
  all: {components: [imu, mag, sync, compass, recorder]}
