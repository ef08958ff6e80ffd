# INS/GNSS on the rtklibexplorer car drive with eleven injected 14.75 s GNSS outages: the
# horizontal drift at the end of each against the RTK fixes (`fusion evaluate runs/drive_ins
# --reference gnss_ref.csv`), and how closely the estimate follows the RTK fixes between them.
# The time alignment below (IMU offset, the receiver's velocity lag) was measured with
# `fusion timing` on a recording of this file's imu and gnss topics. The filter aligns on the GNSS course as the car drives off (its
# engine idling before: block means, not samples, judge stillness), 2 s before the first outage. Drivers as in replay_rtklibexplorer.yaml; the fixes go twice: with the outages to
# the filter, untouched to the recorder as the reference.
# Replays the rtklibexplorer car drive (../tests/data/gnss_imu_drive_rtklibexplorer, see its
# SOURCES.md) without conversion: the headerless IMU CSV by column index (accel in g, gyro in
# deg/s, IMU ticks in ms mapped to GPST with the upstream tag's start, clock scale and 0.125 s
# logging delay), and RTKLIB's .pos file as whitespace-separated columns with the date and time
# joined, vertical velocity up and height above mean sea level.
#   fusion launch launch_configs/replay_rtklibexplorer.yaml --duration 10
vehicle: drive_ins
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
      # at 1752003261.854 s - 0.125 s (upstream's logging delay): 1752003261.729 - 261.916 *
      # 1.000291667 = 1752002999.7366078; minus 0.081 s more, measured on this drive by
      # `fusion timing` (the gyro's turn rate against the course of the RTK positions: 0.51 ->
      # 0.32 deg RMS; gyro bias about the vertical -0.172 deg/s, as at rest, scale 1.0014).
      # Upstream's 0.125 s is the lag of the receiver's velocity (below), not of the IMU.
      time_offset_s: 1752002999.6556078
      # drive_config imu_misalign is [180, -6.79, 185.35]; its pitch sign is the opposite of this
      # driver's convention (v_b = R_bs v_s, R_bs from Euler ZYX): with -6.79 the accelerometer
      # at rest reads 0.24 g forward, with +6.79 it is level. Yaw: 185.35 measured against
      # 174.65 and 180 on this drive (with-GNSS RMSE 1.05 / 4.34 / 2.39 m, resets 2 / 15 / 8).
      mounting_rpy_deg: [180, 6.79, 185.35]
      # the same noise the filter assumes (below), for the samples' published covariance
      gyro_noise_density_dps_rthz: 0.12
      accel_noise_density_mps2_rthz: 0.01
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
      # Eleven 14.75 s outages, at first fix + 40 s + 45 k s (k = 0..10): the car starts at
      # 38 s and parks again at 200-212 s; the first outage begins 2 s after it starts moving.
      outages_s: [40, 14.75, 85, 14.75, 130, 14.75, 175, 14.75, 220, 14.75, 265, 14.75,
                  310, 14.75, 355, 14.75, 400, 14.75, 445, 14.75, 490, 14.75]
  gnss_ref:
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
    topics: {out: gnss_ref}
  sync: {type: synchronizer, parameters: {streams: "imu,gnss", max_wait_ms: 3000, flow_control: true}}
  ins:
    type: ins_filter
    parameters:
      aiding: "gnss,nhc"
      heading_source: gnss_course
      lever_arm_m: [0.0, -0.05, 0.0]        # antenna relative to the IMU (drive_config)
      # drive_config gives 0.0038 deg/s/rtHz and 70 ug/rtHz for a still sensor; this unfiltered log
      # carries the car's vibration (upstream low-passes it at 10 Hz), so the filter takes more,
      # measured with the engine idling (5-35 s): the per-sample spread at 100 Hz is 0.10-0.14
      # m/s^2 (0.01 m/s^2/rtHz) and 0.3-2.2 deg/s (0.06, 0.22, 0.03 deg/s/rtHz: 0.12-0.14 as the
      # RMS over the axes, in the two still stretches). With 0.02 deg/s/rtHz the filter was too
      # sure of its velocity: twice 10 velocity rejections in a row and a reset, 10 s after an
      # outage.
      gyro_noise_density_dps_rthz: 0.12
      accel_noise_density_mps2_rthz: 0.01
      gyro_bias_instability_dps: 0.01
      accel_bias_instability_mps2: 0.01
      initial_position_sigma_m: 0.5
      initial_velocity_sigma_mps: 0.5
      initial_tilt_sigma_rad: 0.02
      initial_heading_sigma_rad: 0.1
      initial_gyro_bias_sigma_dps: 0.1
      initial_accel_bias_sigma_mps2: 0.1
      # The receiver's velocity lags its own positions by 0.128 s (`fusion timing`: against the
      # positions' differences 0.151 -> 0.024 m/s RMS); fused at the fix's stamp moved by the
      # INS's own velocity change over that delay.
      gnss_velocity_delay_s: 0.128
      # RTK says 1 cm: what remains after the timing above is ~5 ms of stamp uncertainty at
      # 7-16 m/s and the lever arm's; the velocity's residual against the positions is 0.024 m/s.
      gnss_position_std_floor_m: 0.03
      gnss_velocity_std_floor_mps: 0.03
  recorder: {type: recorder, parameters: {record: "ins/nav,gnss,gnss_ref", output_dir: ../runs, run_name: drive_ins}}
nodes:
  all: {components: [imu, gnss, gnss_ref, sync, ins, recorder]}
