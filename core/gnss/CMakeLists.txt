# fusion::gnss — GNSS from raw measurements: RINEX observation and GPS navigation files, broadcast
# ephemeris, ionosphere and troposphere models, single-point positioning with RAIM. Pure: Eigen,
# fusion::estimation (chi-square quantiles) and fusion::nav (WGS-84).
fusion_library(
  NAME gnss
  SOURCES src/gps_time.cpp src/rinex_obs.cpp src/rinex_nav.cpp src/ephemeris.cpp src/atmosphere.cpp src/spp.cpp
          src/ubx.cpp src/gps_lnav.cpp src/nmea.cpp src/rtcm3.cpp
          src/receiver_stream.cpp
          src/tight_coupling.cpp src/constellation.cpp
  PUBLIC_DEPS fusion::nav fusion::estimation Eigen3::Eigen)
