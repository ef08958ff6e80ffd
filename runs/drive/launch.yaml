# effective launch configuration of this run (../launch_configs/replay_rtklibexplorer.yaml)
vehicle: drive
components:
  imu:
    type: imu
    parameters:
      source: replay
      file: ../tests/data/gnss_imu_drive_rtklibexplorer/imu_1934.csv
      header: false
      columns: {time: "#6", accel_x: "#0", accel_y: "#1", accel_z: "#2", gyro_x: "#3", gyro_y: "#4", gyro_z: "#5"}
      units: {gyro: deg/s, accel: g}
      time_unit: ms
      time_scale: 1.000291667
      time_offset_s: 1752002999.7366078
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
      columns: {time: "#0 #1", lat: "#2", lon: "#3", alt: "#4", fix_type: "#5", num_sats: "#6", std_n: "#7", std_e: "#8", std_d: "#9", vel_n: "#15", vel_e: "#16", vel_d: "#17", std_vn: "#18", std_ve: "#19", std_vd: "#20"}
      time_unit: datetime
      vertical_velocity: up
      altitude: msl
      geoid_height_m: -17.0
      rtklib_quality: true
      speed: 0
  recorder: {type: recorder, parameters: {record: "imu,gnss", output_dir: ../runs, run_name: drive}}
nodes:
  all: {components: [imu, gnss, recorder]}
log_level: warn
