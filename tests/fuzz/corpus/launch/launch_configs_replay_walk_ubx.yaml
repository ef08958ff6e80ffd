# Loosely against tightly coupled INS/GNSS on a real handheld walk with raw measurements (the
# rtklibexplorer walk, ../tests/data/gnss_imu_walk_rtklibexplorer, see its SOURCES.md): the same
# IMU and the same u-blox RXM-RAWX epochs; `loose` fuses the project's own single-point fixes
# solved from them, `tight` their pseudoranges and range rates with the receiver clock. The log's
# NAV-PVT (the receiver's own RTK solution, gnss_1730_sf.pos) is the reference, never an aid.
#   fusion launch launch_configs/replay_walk_ubx.yaml --idle 2
#   fusion smooth runs/walk_ubx        # the RTS-smoothed passes, nav_<filter>_smoothed.csv
#   fusion evaluate runs/walk_ubx --reference gnss_ref.csv --reference-quality fixed
# The two other conditions of docs/results.md, with --set:
#   GNSS withheld for 15 s three times: --set "components.gnss.parameters.outages_s=[20, 15, 45, 15, 70, 15]"
#   3 satellites for 30 s twice:        --set "components.gnss.parameters.few_satellites_s=[20, 30, 3, 56, 30, 3]"
# (seconds after the first epoch; the RTK reference is fixed until 88 s, the walk is 14-116 s;
# with another run_name, set the filters' smoother_file into its folder too).
vehicle: walk
components:
  imu:
    type: imu
    parameters:
      source: replay
      file: ../tests/data/gnss_imu_walk_rtklibexplorer/imu_1730.csv
      header: false
      columns: {time: "#6", accel_x: "#0", accel_y: "#1", accel_z: "#2", gyro_x: "#3",
                gyro_y: "#4", gyro_z: "#5"}
      units: {gyro: deg/s, accel: g}
      time_unit: ms
      # GPST = tick_s * time_scale + time_offset_s, from imu_1730.csv.tag (RTKLIB TIMETAG: host
      # start 1756402240.961 s GPST, then the host's tick at each write with the byte offset of
      # the CRLF file it was written from). Each row's arrival on the host against its IMU tick:
      # the lower envelope (the rows that waited least) is a line of slope 1.0000117 within 1 ms,
      # 12.1 ms above the start at the first full row (tick 3326345 ms): the IMU clock's rate and
      # the least transport delay. So 1756402240.961 + 0.0121 - 3326.345 * 1.0000117. (Upstream's
      # first-to-last-tick scale, 1.000142, counts the logger's 113 ms start-up burst as drift.)
      time_scale: 1.0000117
      time_offset_s: 1756398914.5891662
      mounting_rpy_deg: [180, 0, -90]   # walk_config's IMU orientation: at rest z reads +1 g
      # the same noise the filters assume (below), for the samples' published covariance
      gyro_noise_density_dps_rthz: 0.01
      accel_noise_density_mps2_rthz: 0.002
      speed: 0
  gnss:
    type: gnss
    # Every GPS ephemeris of the file (only 4 satellites have one), as RINEX post-processing has
    # them; the ionosphere-free L1/L2C combination: the log brings no Klobuchar coefficients.
    parameters: {source: ubx, file: ../tests/data/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx,
                 ephemerides: file, time_base: gpst, ionosphere: dual_frequency, speed: 0}
  gnss_ref:
    type: gnss
    parameters:
      source: replay
      file: ../tests/data/gnss_imu_walk_rtklibexplorer/gnss_1730_sf.pos
      format: whitespace
      header: false
      comment: "%"
      columns: {time: "#0 #1", lat: "#2", lon: "#3", alt: "#4", fix_type: "#5", num_sats: "#6",
                std_n: "#7", std_e: "#8", std_d: "#9", vel_n: "#15", vel_e: "#16", vel_d: "#17",
                std_vn: "#18", std_ve: "#19", std_vd: "#20"}
      time_unit: datetime
      vertical_velocity: up
      altitude: msl
      geoid_height_m: -21.39   # NAV-PVT height - hMSL in this log (test_receiver_rtklib)
      rtklib_quality: true
      speed: 0
    topics: {out: gnss_ref}
  sync: {type: synchronizer, parameters: {streams: "imu,gnss,gnss_raw", max_wait_ms: 3000,
         flow_control: true}}
  # Both filters: walk_config's IMU (0.0038 deg/s/rtHz, 70 ug/rtHz) with margin for a hand that
  # shakes; the antenna 5 cm left of the IMU (walk_config's IMU offset 0.05 m east, GNSS 0); the
  # heading from the GNSS course once walking (no magnetometer in this log). No non-holonomic
  # constraint: a walker's device moves sideways.
  loose:
    type: ins_filter
    parameters: {aiding: gnss, heading_source: gnss_course, lever_arm_m: [0.0, -0.05, 0.0],
                 gyro_noise_density_dps_rthz: 0.01, accel_noise_density_mps2_rthz: 0.002,
                 smoother_file: ../runs/walk_ubx/smoother_loose.bin}
  tight:
    type: ins_filter
    # The receiver clock's frequency is not a TCXO's random walk here: its drift, from the
    # single-point clock against the RTK positions, goes from -62 to -83 m/s over the 134 s (a
    # ramp of 0.16 m/s^2: the oscillator warming up). A frequency random walk covers that ramp
    # over 30 s at one sigma with S_f = 0.16^2 * 30 = 0.8 m^2/s^3; with the TCXO default (0.04)
    # the clock runs away whenever fewer than 4 satellites pin it, and the filter then rejects
    # good ranges (docs/results.md).
    parameters: {aiding: gnss_raw, heading_source: gnss_course, lever_arm_m: [0.0, -0.05, 0.0],
                 clock_frequency_psd_m2ps3: 0.8,
                 gyro_noise_density_dps_rthz: 0.01, accel_noise_density_mps2_rthz: 0.002,
                 smoother_file: ../runs/walk_ubx/smoother_tight.bin}
  recorder: {type: recorder, parameters: {record: "loose/nav,tight/nav,gnss,gnss_raw,gnss_ref,imu",
             output_dir: ../runs, run_name: walk_ubx}}
nodes:
  all: {components: [imu, gnss, gnss_ref, sync, loose, tight, recorder]}
