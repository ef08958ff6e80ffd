# The walk's u-blox log (tests/data/gnss_imu_walk_rtklibexplorer) through the gnss driver's
# source ubx: the project's own single-point fixes from RXM-RAWX with the ephemerides of the
# file's RXM-SFRBX subframes, and the raw stream, recorded (tests/integration/
# test_receiver_rtklib.cpp compares them with rnx2rtkp's on convbin's RINEX of the same file).
vehicle: walk
components:
  gnss:
    type: gnss
    parameters: {source: ubx, file: ../data/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx, speed: 0,
                 ephemerides: file, ionosphere: none}
  recorder: {type: recorder, parameters: {output_dir: ../../runs, run_name: walk_ubx_gnss}}
nodes:
  all: {components: [gnss, recorder]}
