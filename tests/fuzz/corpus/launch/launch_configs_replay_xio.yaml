# Replays ../tests/data/fusion_ahrs_xio/sensor_data.csv (x-io Fusion's example recording: IMU and
# magnetometer in one CSV with a header) through the imu and magnetometer drivers, no conversion
# script: columns by header name, units deg/s, g and uT, time in seconds. The sensor's z axis
# points up (accelerometer +1 g at rest), so the mounting rotation is a 180 deg roll into FRD.
#   fusion launch launch_configs/replay_xio.yaml --duration 10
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
      skip_repeated: true       # the magnetometer updates more slowly than the rows
      speed: 0
  recorder: {type: recorder, parameters: {record: "imu,mag", output_dir: ../runs, run_name: xio}}
nodes:
  all: {components: [imu, mag, recorder]}
