# fusion::nav — frames, rotations, WGS-84, gravity, compass maths. Eigen and fusion::estimation.
fusion_library(
  NAME nav
  SOURCES src/rotation.cpp src/wgs84.cpp src/compass.cpp src/strapdown.cpp src/ins_ekf.cpp src/federated.cpp
          src/ins_smoother.cpp src/ins_timeline.cpp src/federated_master.cpp
          src/output_predictor.cpp src/alignment.cpp src/ahrs.cpp src/gnss_timing.cpp
          src/motion_history.cpp src/magnetic_disturbance.cpp src/ros_frames.cpp
  PUBLIC_DEPS fusion::estimation Eigen3::Eigen)
