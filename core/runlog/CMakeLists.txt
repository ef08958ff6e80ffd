# fusion::runlog — the files of a run folder that the estimators' side writes and the tools read
# (docs/formats/sensor-log.md): nav_<estimator>.csv, truth.csv, health_<publisher>.csv and
# faults.csv (text), smoother_<estimator>.bin (binary): their columns and units, an exact,
# byte-stable writer and a reader of each. The recorder, `fusion smooth`, `fusion
# evaluate` and `fusion report` use it. Built on fusion::sensorlog's CSV; no DDS, no YAML.
fusion_library(
  NAME runlog
  SOURCES src/nav.cpp src/truth.cpp src/health.cpp src/faults.cpp src/smoother.cpp
  PUBLIC_DEPS fusion::sensorlog fusion::nav Eigen3::Eigen)
