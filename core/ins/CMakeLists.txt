# fusion::ins — the local filter of the federated design as a pure unit: alignment, the aided
# error-state EKF, the order of events in sample time, the aiding checks, the wait for a
# fusion-reset master and the rejoin from its fused state. On nav and gnss (the tight coupling);
# no DDS, no YAML.
fusion_library(
  NAME ins
  SOURCES src/local_filter.cpp src/local_filter_alignment.cpp src/local_filter_rejoin.cpp
          src/local_filter_master.cpp src/aid_gnss_fix.cpp src/aid_gnss_raw.cpp src/aid_magnetometer.cpp
          src/aid_nhc.cpp src/filter_status.cpp
  PUBLIC_DEPS fusion::gnss fusion::nav fusion::estimation Eigen3::Eigen)
