# Single-point positioning from raw measurements: the GEONET station 0759 RINEX 2.10 pair
# (../tests/data/rtklib_geonet_0759_3040, see its SOURCES.md) solved by the gnss driver itself
# (core/gnss: broadcast ephemeris, Klobuchar + Saastamoinen, 15 deg mask, RAIM), publishing the
# fixes with their full covariance and the raw measurements per satellite for tightly coupled
# filters (runs/rinex_0759/gnss.csv and gnss_raw.csv):
#   fusion launch launch_configs/replay_rinex_0759.yaml --idle 2
# test_gnss and test_drivers compare the fixes with RTKLIB's and with the station's precise
# position (the mean of RTKLIB's fixed RTK solution against station 3040); see the README.
vehicle: rinex_0759
components:
  gnss:
    type: gnss
    parameters:
      source: rinex
      file: ../tests/data/rtklib_geonet_0759_3040/07590920.05o
      navigation_file: ../tests/data/rtklib_geonet_0759_3040/07590920.05n
      ionosphere: klobuchar       # or dual_frequency (C1/P2 ionosphere-free), none
      troposphere: saastamoinen
      elevation_mask_deg: 15
      raim: true
      speed: 0                    # as fast as the recorder takes it, lossless
  recorder: {type: recorder, parameters: {record: "gnss,gnss_raw", output_dir: ../runs, run_name: rinex_0759}}
nodes:
  all: {components: [gnss, recorder]}
