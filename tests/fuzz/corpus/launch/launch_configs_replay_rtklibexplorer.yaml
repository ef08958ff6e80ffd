# Replays the rtklibexplorer car drive (../tests/data/gnss_imu_drive_rtklibexplorer, see its
# SOURCES.md) without conversion: the headerless IMU CSV by column index (accel in g, gyro in
# deg/s, IMU ticks in ms mapped to GPST with the upstream tag's start, clock scale and 0.125 s
# logging delay), and RTKLIB's .pos file as whitespace-separated columns with the date and time
# joined, vertical velocity up and height above mean sea level.
#   fusion launch launch_configs/replay_rtklibexplorer.yaml --duration 10
vehicle: drive
components:
  imu:
    type: imu
    parameters:
      source: replay
      file: ../tests/data/gnss_imu_drive_rtklibexplorer/imu_1934.csv
      header: false
      columns: {time: "#6", accel_x: "#0", accel_y: "#1", accel_z: "#2", gyro_x: "#3",
                gyro_y: "#4", gyro_z: "#5"}
      units: {gyro: deg/s, accel: g}
      time_unit: ms
      time_scale: 1.000291667
      # GPST (calendar seconds since 1970) = tick_s * scale + offset, offset placing tick 261916 ms
      # at 1752003261.854 s - 0.125 s: 1752003261.729 - 261.916 * 1.000291667
      time_offset_s: 1752002999.7366078
      # drive_config imu_misalign is [180, -6.79, 185.35]; its pitch sign is the opposite of this
      # driver's convention (v_b = R_bs v_s, R_bs from Euler ZYX): with -6.79 the accelerometer
      # at rest reads 0.24 g forward, with +6.79 it is level. The yaw sign is not verified yet.
      mounting_rpy_deg: [180, 6.79, 185.35]
      speed: 0
  gnss:
    type: gnss
    parameters:
      source: replay
      file: ../tests/data/gnss_imu_drive_rtklibexplorer/gnss_1934_sf.pos
      format: whitespace
      header: false
      comment: "%"
      columns: {time: "#0 #1", lat: "#2", lon: "#3", alt: "#4", fix_type: "#5", num_sats: "#6",
                std_n: "#7", std_e: "#8", std_d: "#9", vel_n: "#15", vel_e: "#16", vel_d: "#17",
                std_vn: "#18", std_ve: "#19", std_vd: "#20"}
      time_unit: datetime
      vertical_velocity: up
      altitude: msl
      geoid_height_m: -17.0      # approximate EGM96 undulation near 40.10 N, 105.15 W
      rtklib_quality: true
      speed: 0
  recorder: {type: recorder, parameters: {record: "imu,gnss", output_dir: ../runs, run_name: drive}}
nodes:
  all: {components: [imu, gnss, recorder]}
